// `dembeam run` and `dembeam check`.
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/commands.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/log.hpp"
#include "core/output_dir.hpp"
#include "core/plot_script.hpp"
#include "core/progress.hpp"
#include "core/table_writer.hpp"
#include "coupling/case_loader.hpp"
#include "coupling/cell_case_loader.hpp"
#include "coupling/hybrid_job.hpp"
#include "coupling/pile_job.hpp"

namespace dembeam::app {
namespace fs = std::filesystem;

namespace {

bool is_cell_kind(const std::string& kind) { return kind == "triaxial" || kind == "py_cell"; }

/// Load and validate, or throw UserError(kBadInput) listing every problem. Nothing is written.
coupling::CaseSpec load_or_fail(const std::string& file) {
  const std::string kind = coupling::peek_case_kind(file);
  if (is_cell_kind(kind))
    throw UserError(file + ": a \"" + kind + "\" case runs with `dembeam " +
                        (kind == "triaxial" ? std::string("triaxial") : std::string("py-cell")) +
                        " " + file + "`",
                    exit_code::kBadInput);
  coupling::CaseLoad load = coupling::load_case_file(file);
  if (!load.report.ok()) throw UserError(load.report.str(), exit_code::kBadInput);
  return *load.spec;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Refuse an output folder that holds something other than an earlier run of the same case.
void check_output_folder(const fs::path& dir, const std::string& resolved, bool force) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec))
    throw UserError("output path '" + dir.string() + "' exists and is not a folder",
                    exit_code::kIo);
  if (force || fs::is_empty(dir, ec)) return;
  fs::path prev = dir / "resolved_case.toml";
  if (!fs::exists(prev, ec))
    throw UserError("output folder '" + dir.string() +
                        "' is not empty and holds no dembeam run; choose another -o or pass "
                        "--force to write into it",
                    exit_code::kIo);
  if (read_text(prev) != resolved)
    throw UserError("output folder '" + dir.string() +
                        "' already holds a different run (its resolved_case.toml differs); "
                        "choose another -o or pass --force to overwrite",
                    exit_code::kIo);
}

std::string timestamp() {
  std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace

void register_run(CLI::App& root) {
  auto* cmd = root.add_subcommand("run", "Run a case: pile analysis, writes tables, summary, plots");
  struct Opts {
    std::string case_file, out_dir, resume;
    bool quiet = false, no_plots = false, force = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("case", o->case_file, "Case file (TOML)")->required();
  cmd->add_option("-o,--output", o->out_dir, "Output folder (default: results/<case name>)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress display");
  cmd->add_flag("--no-plots", o->no_plots, "Do not draw PNG plots");
  cmd->add_flag("--force", o->force, "Write into an output folder that holds another run");
  cmd->add_option("--resume", o->resume,
                  "Continue a killed run of the same case in this folder (hybrid: from its "
                  "hybrid_checkpoint.bin; the result equals an uninterrupted run)");
  cmd->callback([o]() {
    coupling::CaseSpec spec = load_or_fail(o->case_file);
    const std::string resolved = coupling::resolved_case_toml(spec);
    const bool resume = !o->resume.empty();
    fs::path dir = resume ? fs::path(o->resume)
                          : (o->out_dir.empty() ? fs::path("results") / spec.name : fs::path(o->out_dir));
    if (resume) {
      std::error_code ec;
      if (!fs::exists(dir / "resolved_case.toml", ec))
        throw UserError("--resume " + dir.string() + ": no resolved_case.toml there (not a run folder)",
                        exit_code::kIo);
      if (read_text(dir / "resolved_case.toml") != resolved)
        throw UserError("--resume " + dir.string() +
                            ": the folder holds a run of a different case (its resolved_case.toml differs)",
                        exit_code::kBadInput);
    } else {
      check_output_folder(dir, resolved, o->force);
    }
    OutputDir out(dir);

    // Log: everything to run.log, warnings and errors also to the terminal.
    std::ofstream logf(dir / "run.log", resume ? std::ios::app : std::ios::trunc);
    if (!logf) throw UserError("cannot write '" + (dir / "run.log").string() + "'", exit_code::kIo);
    auto start = std::chrono::steady_clock::now();
    log::set_level(log::Level::kInfo);
    log::set_sink([&logf, start](log::Level lv, const std::string& msg) {
      double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      char stamp[32];
      std::snprintf(stamp, sizeof stamp, "[%9.3f s] ", t);
      const char* tag = lv == log::Level::kError  ? "error: "
                        : lv == log::Level::kWarn ? "warning: "
                                                  : "";
      logf << stamp << tag << msg << '\n';
      logf.flush();
      if (lv <= log::Level::kWarn) std::cerr << tag << msg << '\n';
    });
    Progress::set_quiet_default(o->quiet);

    out.write("resolved_case.toml", resolved);
    Json summary = Json::object();
    summary["case"] = spec.name;
    summary["case_file"] = fs::absolute(o->case_file).string();
    summary["started_utc"] = timestamp();
    summary["version"] = version_text();
    summary["status"] = "incomplete";
    const std::string running = "running (a summary left in this state means the run was killed)";
    summary["status_reason"] = running;
    out.write("summary.json", summary.dump());
    DB_INFO("dembeam run " << o->case_file << " -> " << dir.string());
    DB_INFO(version_text());

    coupling::RunOptions ro;
    ro.quiet = o->quiet;
    ro.plots = spec.output.plots && !o->no_plots;
    ro.critical_length = spec.output.critical_length;
    ro.case_name = spec.name;
    int rc = exit_code::kInternal;
    const bool hybrid = spec.kind == coupling::CaseKind::kHybrid;
    // A job that throws (an output that cannot be written, a bad checkpoint): the summary says
    // why, best effort (the disk may be full), then the error goes on to main.
    const auto record_failure = [&](const std::string& why, int code) {
      summary["status"] = "incomplete";
      summary["status_reason"] = why;
      summary["exit_code"] = code;
      summary["finished_utc"] = timestamp();
      try {
        out.write("summary.json", summary.dump());
        if (hybrid) out.write("hybrid_summary.json", summary.dump());
      } catch (const std::exception&) {
      }
    };
    try {
    if (hybrid) {
      coupling::HybridSpec h = spec.hybrid;
      h.analysis = spec.analysis;
      h.checkpoint_file = (dir / "hybrid_checkpoint.bin").string();
      h.resume = resume;
      if (resume) DB_INFO("--resume: continuing from " << h.checkpoint_file);
      if (!spec.cell_case_file.empty()) {
        coupling::CellCaseLoad cl = coupling::load_cell_case_file(spec.cell_case_file);
        if (cl.spec) out.write("resolved_cell_case.toml", coupling::resolved_cell_case_toml(*cl.spec));
      }
      summary["analysis"] = "hybrid";
      rc = coupling::run_hybrid_job(h, out, ro, &summary);
      if (ro.plots && rc != exit_code::kInterrupted) {
        const std::string title = "--title " + shell_quote(spec.name);
        bool drawn = run_plot_script("plot_pile.py", out.path(), title);
        drawn = run_plot_script("plot_hybrid.py", out.path(), title) && drawn;
        summary["plots"] = drawn;
      }
    } else {
      rc = coupling::run_pile_job(spec.analysis, out, ro, &summary);
    }
    } catch (const UserError& e) {
      record_failure(e.what(), e.exit_code());
      throw;
    } catch (const std::exception& e) {
      record_failure(std::string("internal error: ") + e.what(), exit_code::kInternal);
      throw;
    }
    if (rc == exit_code::kInterrupted)
      DB_WARN("stopped by a signal; continue with --resume " << dir.string());

    // The jobs set status and reason; make sure neither is left at its "running" value.
    if (rc == exit_code::kOk) {
      summary["status"] = "complete";
      summary["status_reason"] = "all load steps converged";
    } else {
      summary["status"] = "incomplete";
      if (summary["status_reason"].dump(0) == Json(running).dump(0))
        summary["status_reason"] = "stopped with exit code " + std::to_string(rc) + " (see run.log)";
    }
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    summary["wall_time_s"] = wall;
    summary["finished_utc"] = timestamp();
    summary["exit_code"] = rc;
    out.write("summary.json", summary.dump());
    DB_INFO("finished with exit code " << rc << " in " << wall << " s");
    log::set_sink(nullptr);
    log::set_level(log::Level::kWarn);
    std::cout << (rc == exit_code::kOk ? "done" : "stopped early (see summary.json and run.log)")
              << ": results in " << fs::absolute(dir).string() << "\n"
              << "  summary.json, resolved_case.toml, run.log, *.csv";
    if (ro.plots) std::cout << ", plots/*.png";
    std::cout << "\n";
    exit_status() = rc;
  });
}

void register_check(CLI::App& root) {
  auto* cmd = root.add_subcommand(
      "check", "Validate a case file and print the resolved case (every default filled in)");
  auto file = std::make_shared<std::string>();
  cmd->add_option("case", *file, "Case file (TOML)")->required();
  cmd->callback([file]() {
    if (is_cell_kind(coupling::peek_case_kind(*file))) {
      coupling::CellCaseLoad cl = coupling::load_cell_case_file(*file);
      if (!cl.report.ok()) throw UserError(cl.report.str(), exit_code::kBadInput);
      std::cout << coupling::resolved_cell_case_toml(*cl.spec);
      exit_status() = exit_code::kOk;
      return;
    }
    coupling::CaseSpec spec = load_or_fail(*file);
    std::cout << coupling::resolved_case_toml(spec);
    exit_status() = exit_code::kOk;
  });
}

}  // namespace dembeam::app
