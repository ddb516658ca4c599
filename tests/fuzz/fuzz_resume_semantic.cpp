// Semantic libFuzzer target of resuming: a saved hybrid state that was mutated and re-sealed
// (valid frame, valid checksum) must be refused, or resume to the uninterrupted run's result bit
// for bit, or differ only through the fields that are the saved data itself.
//
// The cases are the tiny Scheme A and Scheme B hybrids of tests/fuzz/saved_formats.hpp (stand-in
// cells). At start-up the target runs each uninterrupted, keeps every checkpoint it writes (the
// references: Scheme A's curve set after every cell extension and at the end, Scheme B's state
// after every load step) and checks that resuming from each gives the uninterrupted result. An
// input is a saved file (its frame kind picks the scheme; the seeds are the references); its
// payload is re-sealed and resumed. A complete result other than the uninterrupted one is
// allowed only when the payload has the size of a reference and every field in which it differs
// from it is data:
//   Scheme A: the p values of the curve points (the cells' measurements), the y values within
//     1e-9 D of the case's grid point (a DEM cell's kinematic pile arrives within round-off),
//     the largest request, and a cell's own state (a stand-in's 7 doubles; a DEM cell's grains);
//     the last p of a cell only together with that cell's state or last y; the work counters
//     and the prefetch position (range- and cross-checked by the reader, never in the physics);
//   Scheme B: the sub-step deflections u, interface offsets x and forces p, the statistics of
//     the step reports (iterations, cut-backs, residuals, timings), the interface accelerator's
//     state, the cells' states and their work counters.
// Everything else is fixed by the case (counts, tags, depths, the grid, step numbers, the load
// path's sub-step loads, the report structure) and a change of it must be refused: any such
// input resuming to a different complete result traps. The data fields cannot be checked
// without redoing the work they save: any check computed from the file's own bytes can be
// recomputed by whoever re-seals it, as the frame checksum is here; the checksum catches every
// accidental damage of one byte and other damage with probability 1 - 2^-64.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "tests/fuzz/saved_formats.hpp"

using namespace dembeam;
using namespace dembeam::coupling;

namespace {

/// The physics of a result, for bit-for-bit comparison.
std::vector<double> digest(const beam::LoadPathResult& r) {
  std::vector<double> d{double(r.complete), double(r.steps.size())};
  for (const beam::StepResult& s : r.steps) {
    for (double v : {s.head_shear_N, s.head_moment_Nm, s.head_deflection_m, s.head_rotation_rad}) d.push_back(v);
    for (const auto* v : {&s.profile.y_m, &s.profile.theta_rad, &s.profile.M_Nm, &s.profile.V_N, &s.profile.p_N_m})
      d.insert(d.end(), v->begin(), v->end());
  }
  return d;
}
std::vector<double> digest(const SchemeBResult& r) {
  std::vector<double> d = digest(static_cast<const beam::LoadPathResult&>(r));
  for (const auto& c : r.cell_y) d.insert(d.end(), c.begin(), c.end());
  for (const auto& c : r.cell_p) d.insert(d.end(), c.begin(), c.end());
  for (const auto& s : r.springs) d.insert(d.end(), s.y_m.begin(), s.y_m.end()), d.insert(d.end(), s.p_N_m.begin(), s.p_N_m.end());
  return d;
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

std::vector<double> resume_a(const std::string& payload) {
  auto set = fuzz::tiny_curve_set();
  const SchemeAProgress pr = set->load(payload);
  SchemeAOptions o;
  o.resume = &pr;
  return digest(run_scheme_a(fuzz::tiny_scheme_a_spec(), set, o).analysis);
}
std::vector<double> resume_b(const std::string& payload) { return digest(fuzz::tiny_scheme_b(payload, nullptr)); }

// ---- the field map of a reference payload ------------------------------------------------------

enum Cls : unsigned char {
  kFixed,    // fixed by the case: a change must be refused (or leave the result as it is)
  kData,     // saved data
  kY,        // a curve point's y: data within 1e-9 D of the grid
  kLastP,    // a cell's last p: data only with that cell's state or last y
  kCellState // a cell's state (data)
};
struct Map {
  std::vector<Cls> cls;
  std::vector<int> owner;  // cell of a kY / kLastP / kCellState byte, else -1
  std::vector<std::size_t> start;  // offset of the field holding the byte
  std::vector<std::size_t> last_y;  // per cell: offset of its last y
};
struct Walker {
  const std::string& b;
  Map m;
  std::size_t pos = 0;
  explicit Walker(const std::string& bytes) : b(bytes) {
    m.cls.assign(b.size(), kFixed);
    m.owner.assign(b.size(), -1);
    m.start.assign(b.size(), 0);
  }
  std::int64_t i64(Cls c = kFixed, int owner = -1) {
    std::int64_t v;
    std::memcpy(&v, b.data() + pos, 8);
    mark(8, c, owner);
    return v;
  }
  void f64(Cls c, int owner = -1) { mark(8, c, owner); }
  void mark(std::size_t n, Cls c, int owner) {
    for (std::size_t k = 0; k < n; ++k) m.cls[pos + k] = c, m.owner[pos + k] = owner, m.start[pos + k] = pos;
    pos += n;
  }
  /// a string: length fixed, bytes of class c
  std::size_t str(Cls c, int owner = -1) {
    const std::int64_t n = i64();
    mark(static_cast<std::size_t>(n), c, owner);
    return static_cast<std::size_t>(n);
  }
};

Map map_a(const std::string& b) {
  Walker w(b);
  w.str(kFixed);
  const std::int64_t cells = w.i64();
  w.m.last_y.resize(cells);
  for (int c = 0; c < cells; ++c) {
    w.i64();           // cache blob length
    w.f64(kFixed);     // depth
    const std::int64_t n = w.i64();
    for (std::int64_t k = 0; k < n; ++k) {
      if (k == n - 1) w.m.last_y[c] = w.pos;
      w.f64(k == 0 ? kFixed : kY, c);
      w.f64(k == 0 ? kFixed : (k == n - 1 ? kLastP : kData), c);
    }
    w.f64(kData);  // largest request
    for (int j = 0; j < 4; ++j) w.i64(kData);  // the curve's moves, the cell's moves, steps, work_s
    w.str(kCellState, c);
  }
  // the run's progress: the prefetch position and the counts (data: they change no result)
  for (int j = 0; j < 6; ++j) w.i64(kData);
  const std::int64_t n = w.i64();
  for (std::int64_t k = 0; k < 2 * n; ++k) w.i64(kData);
  return w.m;
}

Map map_b(const std::string& b) {
  Walker w(b);
  w.str(kFixed);
  w.i64(), w.i64(), w.i64();  // first step, cells, DOFs
  const std::int64_t nrec = w.i64();
  for (std::int64_t k = 0; k < nrec; ++k) {
    w.i64();                                  // step
    for (int j = 0; j < 4; ++j) w.f64(kFixed);  // load: on the case's load path
    for (int v = 0; v < 3; ++v) {              // u, x, p
      const std::int64_t n = w.i64();
      for (std::int64_t j = 0; j < n; ++j) w.f64(kData);
    }
  }
  const std::int64_t nrep = w.i64();
  for (std::int64_t k = 0; k < nrep; ++k) {
    w.i64(), w.i64();                               // step, substeps
    for (int j = 0; j < 5; ++j) w.i64(kData);       // cutbacks, iterations, beam its, columns used/dropped
    w.i64();                                        // converged
    for (int j = 0; j < 5; ++j) w.f64(kData);       // residuals, timings
    const std::int64_t ni = w.i64();
    for (std::int64_t j = 0; j < ni; ++j) w.i64(kData);
    const std::int64_t nh = w.i64();
    for (std::int64_t j = 0; j < nh; ++j) w.f64(kData);
    w.str(kFixed);                                  // message (empty for a converged step)
  }
  w.str(kData);  // accelerator
  for (int c = 0; c < 3; ++c) w.str(kCellState, c);
  w.i64(kData);
  w.f64(kData), w.f64(kData);
  for (int j = 0; j < 3 * 3; ++j) w.i64(kData);  // every cell's moves, steps, work_s
  return w.m;
}

struct Ref {
  std::string payload;
  Map map;
};
struct Scheme {
  std::vector<Ref> refs;
  std::vector<double> result;  // the uninterrupted run
};

double get_f64(const std::string& b, std::size_t at) {
  double v;
  std::memcpy(&v, b.data() + at, 8);
  return v;
}

/// True when `p` differs from `r` only in data fields.
bool only_data(const Ref& r, const std::string& p, bool scheme_a) {
  std::map<int, bool> state_or_y;  // cell -> its state or last y changed
  std::vector<std::size_t> diff;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p[k] != r.payload[k]) diff.push_back(k);
  for (std::size_t k : diff) {
    const int c = r.map.owner[k];
    if (r.map.cls[k] == kCellState) state_or_y[c] = true;
    if (scheme_a && r.map.cls[k] == kY && r.map.last_y[c] == r.map.start[k]) state_or_y[c] = true;
  }
  const double D = 0.25;  // the tiny cases' pile
  for (std::size_t k : diff) {
    switch (r.map.cls[k]) {
      case kFixed: return false;
      case kData: case kCellState: break;
      case kY: {
        const std::size_t at = r.map.start[k];
        if (!(std::abs(get_f64(p, at) - get_f64(r.payload, at)) <= 2e-9 * D)) return false;
        break;
      }
      case kLastP:
        if (!state_or_y[r.map.owner[k]]) return false;
        break;
    }
  }
  return true;
}

Scheme make_a() {
  Scheme s;
  auto set = fuzz::tiny_curve_set();
  s.refs.push_back({set->save(), {}});
  SchemeAOptions ao;
  ao.on_extend = [&](const SchemeAProgress& p) { s.refs.push_back({set->save(p), {}}); };
  const SchemeAResult a = run_scheme_a(fuzz::tiny_scheme_a_spec(), set, ao);
  if (!a.analysis.complete) __builtin_trap();
  s.refs.push_back({set->save(a.progress), {}});
  s.result = digest(a.analysis);
  for (Ref& r : s.refs) {
    r.map = map_a(r.payload);
    if (!same_bits(resume_a(r.payload), s.result)) __builtin_trap();  // a genuine checkpoint resumes exactly
  }
  return s;
}

Scheme make_b() {
  Scheme s;
  std::vector<std::string> saves;
  const SchemeBResult b = fuzz::tiny_scheme_b("", &saves);
  if (!b.complete) __builtin_trap();
  s.result = digest(b);
  for (const std::string& p : saves) {
    s.refs.push_back({p, map_b(p)});
    if (!same_bits(resume_b(p), s.result)) __builtin_trap();
  }
  return s;
}

const Scheme& scheme_a() {
  static const Scheme s = make_a();
  return s;
}
const Scheme& scheme_b() {
  static const Scheme s = make_b();
  return s;
}

void check(const std::string& payload, bool a) {
  const Scheme& s = a ? scheme_a() : scheme_b();
  std::vector<double> r;
  try {
    r = a ? resume_a(payload) : resume_b(payload);
  } catch (const UserError&) {
    return;  // refused
  }
  if (r.empty() || r[0] == 0.0) return;  // not complete
  if (same_bits(r, s.result)) return;    // the uninterrupted result
  for (const Ref& ref : s.refs)
    if (ref.payload.size() == payload.size() && only_data(ref, payload, a)) return;
  std::fprintf(stderr, "fuzz_resume_semantic: a re-sealed %s checkpoint changed outside its data resumed to a "
                       "different complete result\n", a ? "Scheme A" : "Scheme B");
  __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)scheme_a();
  (void)scheme_b();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string in(reinterpret_cast<const char*>(data), size);
  std::uint32_t kind = 0;
  if (size >= blob::kHeaderBytes) std::memcpy(&kind, data + 8, 4);
  const bool a = kind != static_cast<std::uint32_t>(blob::Kind::kSchemeBState);
  const blob::Kind k = a ? blob::Kind::kCurveSet : blob::Kind::kSchemeBState;
  try {
    check(blob::unseal(in, fuzz::expect(k), "fuzz.bin"), a);  // as it is: the frame's checks
  } catch (const UserError&) {
  }
  check(fuzz::payload_of(in), a);  // re-sealed
  return 0;
}
