// `dembeam triaxial CASE.toml` and `dembeam py-cell CASE.toml`: the DEM cell cases. The jobs
// are coupling::run_triaxial_job and coupling::run_py_cell_job (coupling/jobs/cell_jobs.hpp); the run
// folder is core/run_frame.hpp's.
#include <filesystem>
#include <iostream>

#include "app/commands.hpp"
#include "core/cache_store.hpp"
#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/log.hpp"
#include "core/run_frame.hpp"
#include "coupling/schema/cell_case_loader.hpp"
#include "coupling/cells/mpi_ranks.hpp"
#include "coupling/jobs/cell_jobs.hpp"

namespace dembeam::app {
namespace fs = std::filesystem;
namespace {

coupling::CellCaseSpec load_cell_or_fail(const std::string& file, coupling::CellCaseKind want) {
  coupling::CellCaseLoad load = coupling::load_cell_case_file(file);
  if (!load.report.ok()) throw UserError(load.report.str(), exit_code::kBadInput);
  if (load.spec->kind != want)
    throw UserError(file + ": [case] kind = \"" + coupling::to_string(load.spec->kind) +
                        "\" — use `dembeam " +
                        (load.spec->kind == coupling::CellCaseKind::kPyCell ? "py-cell" : "triaxial") +
                        "` for it",
                    exit_code::kBadInput);
  return *load.spec;
}

struct CellOpts {
  std::string case_file, out_dir, resume, cache_dir;
  bool quiet = false, no_plots = false, force = false, no_cache = false;
};

using CellJob = int (*)(const coupling::CellCaseSpec&, const OutputDir&, const coupling::RunOptions&, Json*);

void register_cell_command(CLI::App& root, const char* name, const char* kind, const char* about,
                           coupling::CellCaseKind want, CellJob job, bool uses_cache) {
  auto* cmd = root.add_subcommand(name, about);
  auto o = std::make_shared<CellOpts>();
  cmd->add_option("case", o->case_file, "Cell case file (TOML)")->required();
  cmd->add_option("-o,--output", o->out_dir, "Output folder (default: results/<case name>)");
  cmd->add_option("--resume", o->resume, "Continue an interrupted run in this folder (bit-identical)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress display");
  cmd->add_flag("--no-plots", o->no_plots, "Do not draw PNG plots");
  cmd->add_flag("--force", o->force, "Write into an output folder that holds another run");
  if (uses_cache) add_cache_options(cmd, o->cache_dir, o->no_cache);
  cmd->callback([o, name, kind, want, job, uses_cache]() {
    const coupling::CellCaseSpec spec = load_cell_or_fail(o->case_file, want);
    if (coupling::mpi_ranks::size() > 1)
      throw UserError(std::string("dembeam ") + name + " runs in one process: run it without mpirun (a hybrid " +
                          "case spreads its cells over MPI ranks)",
                      exit_code::kBadInput);
    RunFrame f({spec.name, o->out_dir, o->resume, coupling::resolved_cell_case_toml(spec), o->force, o->quiet});
    DB_INFO("dembeam " << name << " " << o->case_file << " -> " << f.dir().string());
    coupling::RunOptions ro;
    ro.quiet = o->quiet;
    ro.plots = spec.output.plots && !o->no_plots;
    ro.case_name = spec.name;
    ro.resume = f.resume();
    if (uses_cache) ro.cache_dir = cache::resolve_dir(o->cache_dir, o->no_cache).string();
    Json summary = Json::object();
    summary["case"] = spec.name;
    summary["kind"] = kind;
    summary["started_utc"] = utc_timestamp();
    summary["version"] = version_text();
    int rc = exit_code::kInternal;
    try {
      rc = job(spec, f.out(), ro, &summary);
    } catch (const UserError& e) {
      f.record_failure(summary, e.what(), e.exit_code());
      throw;
    } catch (const std::exception& e) {
      f.record_failure(summary, std::string("internal error: ") + e.what(), exit_code::kInternal);
      throw;
    }
    f.finish(summary, rc);
    std::cout << (rc == exit_code::kOk ? "done" : "stopped early (see summary.json and run.log)")
              << ": results in " << fs::absolute(f.dir()).string() << "\n";
    exit_status() = rc;
  });
}

}  // namespace

void register_triaxial(CLI::App& root) {
  register_cell_command(root, "triaxial", "triaxial",
                        "Triaxial calibration cell (seed §2.2): stress-strain, modulus, peak, porosity; "
                        "optional kn/f calibration",
                        coupling::CellCaseKind::kTriaxial, &coupling::run_triaxial_job, false);
}

void register_py_cell(CLI::App& root) {
  register_cell_command(root, "py-cell", "py_cell",
                        "Pile-segment cells (seed §3.1): p-y curves at one or several depths, K and p_u, "
                        "VTK snapshots, checkpoints",
                        coupling::CellCaseKind::kPyCell, &coupling::run_py_cell_job, true);
}

}  // namespace dembeam::app
