// core/output_dir: the run-folder lock and the case-name rule.
//  - a second lock on a folder (same process or another) is refused with exit 3 naming the
//    folder and the holder's pid; the lock is released when its holder ends, a kill -9 included
//    (the left-over lock file is then stale and is taken over);
//  - case names that would put results/<name> outside results/ are refused.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <string>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/output_dir.hpp"
#include "tests/support/scratch.hpp"

using namespace dembeam;
namespace fs = std::filesystem;

namespace {
fs::path fresh_dir(const std::string& tag) {
  const fs::path d = dembeam::test::scratch_path("lock_" + tag);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("run lock: a second holder is refused naming the folder and the holder", "[core][lock]") {
  const fs::path d = fresh_dir("two");
  {
    RunLock first(d);
    CHECK(first.stale().empty());
    try {
      RunLock second(d);
      FAIL("a second lock was granted");
    } catch (const UserError& e) {
      const std::string m = e.what();
      CHECK(e.exit_code() == exit_code::kIo);
      CHECK(m.find(d.string()) != std::string::npos);
      CHECK(m.find("pid " + std::to_string(::getpid())) != std::string::npos);
    }
  }
  CHECK_FALSE(fs::exists(d / "run.lock"));  // released and removed
  RunLock again(d);                         // free again
}

TEST_CASE("run lock: released by a killed holder, its stale file taken over", "[core][lock]") {
  const fs::path d = fresh_dir("kill");
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::close(ready[0]);
    try {
      RunLock l(d);
      (void)::write(ready[1], "x", 1);
      ::pause();
    } catch (...) {
    }
    ::_exit(1);
  }
  ::close(ready[1]);
  char c;
  REQUIRE(::read(ready[0], &c, 1) == 1);
  ::close(ready[0]);
  try {
    RunLock l(d);
    FAIL("granted while the child holds it");
  } catch (const UserError& e) {
    CHECK(std::string(e.what()).find("pid " + std::to_string(child)) != std::string::npos);
  }
  ::kill(child, SIGKILL);
  int st = 0;
  ::waitpid(child, &st, 0);
  REQUIRE(fs::exists(d / "run.lock"));  // left behind by the kill
  RunLock taken(d);
  CHECK(taken.stale().find("pid " + std::to_string(child)) != std::string::npos);
}

TEST_CASE("case names that leave results/ are refused", "[core][lock]") {
  for (const char* bad : {"..", ".", "../x", ".hidden", "a/b", "", "x\\y"}) {
    INFO(bad);
    CHECK_FALSE(case_name_problem(bad).empty());
  }
  for (const char* ok : {"seed_pile_126", "a.b-c", "x..y"}) CHECK(case_name_problem(ok).empty());
}
