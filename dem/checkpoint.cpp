// Full-state checkpoint/restore of the Engine: binary, versioned, FNV-1a-64 checksummed.
// Layout: magic "DBDEMCKP" (8 bytes) | u32 version | u64 payload bytes | payload | u64 FNV-1a
// of the payload. Everything that the next step reads is stored (particles in slot order,
// half list with history and pair reactions, wall candidates, servo state, counters), so a
// restored run continues bit-identically.
#include <cstring>
#include <fstream>
#include <iterator>
#include <type_traits>

#include "core/check.hpp"
#include "core/exit_codes.hpp"
#include "core/output_dir.hpp"
#include "dem/engine.hpp"

namespace dembeam::dem {
namespace {

constexpr char kMagic[8] = {'D', 'B', 'D', 'E', 'M', 'C', 'K', 'P'};
constexpr std::uint32_t kVersion = 1;

std::uint64_t fnv1a(const char* d, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(d[i]);
    h *= 1099511628211ull;
  }
  return h;
}

struct Writer {
  std::string b;
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    b.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    b.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void mat(const Eigen::MatrixXd& m) {
    put<std::int64_t>(m.rows());
    put<std::int64_t>(m.cols());
    b.append(reinterpret_cast<const char*>(m.data()), static_cast<std::size_t>(m.size()) * sizeof(double));
  }
  void str(const std::string& s) {
    put<std::uint64_t>(s.size());
    b.append(s);
  }
};

struct Reader {
  const std::string& b;
  std::size_t pos, end;
  void need(std::size_t n) {
    if (pos + n > end)
      throw UserError("checkpoint payload ends early (inconsistent content)", exit_code::kIo);
  }
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  template <class T>
  void vec(std::vector<T>& v) {
    const auto n = get<std::uint64_t>();
    need(n * sizeof(T));
    v.resize(n);
    if (n > 0)  // an empty vector's data() may be null: memcpy(null, ..., 0) is undefined
      std::memcpy(static_cast<void*>(v.data()), b.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
  }
  template <class M>
  void mat(M& m) {
    const auto r = get<std::int64_t>(), c = get<std::int64_t>();
    need(static_cast<std::size_t>(r * c) * sizeof(double));
    m.resize(r, c);
    if (r * c > 0)
      std::memcpy(m.data(), b.data() + pos, static_cast<std::size_t>(r * c) * sizeof(double));
    pos += static_cast<std::size_t>(r * c) * sizeof(double);
  }
  std::string str() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s = b.substr(pos, n);
    pos += n;
    return s;
  }
};

void put_wc(Writer& w, const WallContacts& c) {
  w.vec(c.particle); w.vec(c.hist); w.vec(c.force); w.vec(c.arm);
}
void get_wc(Reader& r, WallContacts& c) {
  r.vec(c.particle); r.vec(c.hist); r.vec(c.force); r.vec(c.arm);
}
void put_v3(Writer& w, const Eigen::Vector3d& v) { for (int k = 0; k < 3; ++k) w.put(v[k]); }
void get_v3(Reader& r, Eigen::Vector3d& v) { for (int k = 0; k < 3; ++k) v[k] = r.get<double>(); }

}  // namespace

std::string Engine::checkpoint() const {
  Writer w;
  w.put(contact_);
  w.put(spec_);
  w.put<double>(time_);
  w.put(counters_);
  w.put<std::uint8_t>(initialized_);
  w.put<std::uint8_t>(rebuild_pending_);
  w.put<double>(r_min_);
  w.mat(p_.x); w.mat(p_.v); w.mat(p_.w); w.mat(p_.f); w.mat(p_.t);
  w.mat(p_.r); w.mat(p_.m); w.mat(p_.inv_m); w.mat(p_.inv_i);
  w.vec(p_.id);
  w.mat(x_build_);
  w.vec(row_); w.vec(nbr_); w.vec(hist_); w.vec(react_); w.vec(tslot_); w.vec(trow_); w.vec(tpair_);
  w.vec(wrow_); w.vec(went_);
  w.put<std::uint64_t>(planes_.size());
  for (const PlaneWall& pw : planes_) {
    w.str(pw.name);
    put_v3(w, pw.point); put_v3(w, pw.normal);
    w.put(pw.motion);
    put_v3(w, pw.velocity);
    w.put(pw.friction); w.put(pw.target_stress); w.put(pw.area); w.put(pw.servo_alpha);
    w.put(pw.servo_max_velocity);
    put_v3(w, pw.force); put_v3(w, pw.moment); w.put(pw.n_contacts);
    put_wc(w, pw.contacts);
    put_v3(w, pw.point_at_build);
  }
  w.str(pile_.name);
  put_v3(w, pile_.centre); w.put(pile_.radius); w.put(pile_.z_min); w.put(pile_.z_max);
  put_v3(w, pile_.velocity); w.put(pile_.friction); w.put<std::uint8_t>(pile_.active);
  put_v3(w, pile_.force); put_v3(w, pile_.moment); w.put(pile_.n_contacts);
  put_wc(w, pile_.contacts);
  put_v3(w, pile_.centre_at_build);

  std::string out(kMagic, 8);
  const std::uint32_t ver = kVersion;
  const std::uint64_t len = w.b.size();
  out.append(reinterpret_cast<const char*>(&ver), 4);
  out.append(reinterpret_cast<const char*>(&len), 8);
  out += w.b;
  const std::uint64_t h = fnv1a(w.b.data(), w.b.size());
  out.append(reinterpret_cast<const char*>(&h), 8);
  return out;
}

void Engine::restore(const std::string& blob) {
  constexpr std::size_t head = 8 + 4 + 8;
  if (blob.size() < head + 8)
    throw UserError("checkpoint too short (" + std::to_string(blob.size()) +
                        " bytes): truncated or not a dembeam DEM checkpoint", exit_code::kIo);
  if (std::memcmp(blob.data(), kMagic, 8) != 0)
    throw UserError("not a dembeam DEM checkpoint (bad magic number)", exit_code::kIo);
  std::uint32_t ver;
  std::uint64_t len, h;
  std::memcpy(&ver, blob.data() + 8, 4);
  std::memcpy(&len, blob.data() + 12, 8);
  if (ver != kVersion)
    throw UserError("checkpoint format version " + std::to_string(ver) +
                        " is not supported by this build (reads version " +
                        std::to_string(kVersion) + ")", exit_code::kIo);
  if (blob.size() != head + len + 8)
    throw UserError("checkpoint truncated or padded: header announces " +
                        std::to_string(head + len + 8) + " bytes, file has " +
                        std::to_string(blob.size()), exit_code::kIo);
  std::memcpy(&h, blob.data() + head + len, 8);
  if (fnv1a(blob.data() + head, len) != h)
    throw UserError("checkpoint checksum mismatch (FNV-1a): the file is corrupted", exit_code::kIo);

  Reader r{blob, head, head + len};
  contact_ = r.get<ContactSpec>();
  spec_ = r.get<EngineSpec>();
  time_ = r.get<double>();
  counters_ = r.get<EngineCounters>();
  initialized_ = r.get<std::uint8_t>();
  rebuild_pending_ = r.get<std::uint8_t>();
  r_min_ = r.get<double>();
  r.mat(p_.x); r.mat(p_.v); r.mat(p_.w); r.mat(p_.f); r.mat(p_.t);
  r.mat(p_.r); r.mat(p_.m); r.mat(p_.inv_m); r.mat(p_.inv_i);
  r.vec(p_.id);
  r.mat(x_build_);
  r.vec(row_); r.vec(nbr_); r.vec(hist_); r.vec(react_); r.vec(tslot_); r.vec(trow_); r.vec(tpair_);
  r.vec(wrow_); r.vec(went_);
  planes_.resize(r.get<std::uint64_t>());
  for (PlaneWall& pw : planes_) {
    pw.name = r.str();
    get_v3(r, pw.point); get_v3(r, pw.normal);
    pw.motion = r.get<WallMotion>();
    get_v3(r, pw.velocity);
    pw.friction = r.get<double>(); pw.target_stress = r.get<double>(); pw.area = r.get<double>();
    pw.servo_alpha = r.get<double>(); pw.servo_max_velocity = r.get<double>();
    get_v3(r, pw.force); get_v3(r, pw.moment); pw.n_contacts = r.get<int>();
    get_wc(r, pw.contacts);
    get_v3(r, pw.point_at_build);
  }
  pile_.name = r.str();
  get_v3(r, pile_.centre); pile_.radius = r.get<double>(); pile_.z_min = r.get<double>();
  pile_.z_max = r.get<double>();
  get_v3(r, pile_.velocity); pile_.friction = r.get<double>(); pile_.active = r.get<std::uint8_t>();
  get_v3(r, pile_.force); get_v3(r, pile_.moment); pile_.n_contacts = r.get<int>();
  get_wc(r, pile_.contacts);
  get_v3(r, pile_.centre_at_build);
  if (r.pos != r.end) throw UserError("checkpoint has trailing data (inconsistent content)", exit_code::kIo);
  resolve();
}

void Engine::save_checkpoint(const std::filesystem::path& file) const {
  write_file_atomic(file, checkpoint());
}

void Engine::load_checkpoint(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UserError("cannot read checkpoint " + file.string(), exit_code::kIo);
  std::string blob((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    restore(blob);
  } catch (const UserError& e) {
    throw UserError(file.string() + ": " + e.what(), exit_code::kIo);
  }
}

}  // namespace dembeam::dem
