#pragma once
// The outputs a run records as it goes: gauges.csv and pressure.csv (a row per sample of the
// scene's gauges and sensors, read with the library's probes), their series for the metrics,
// particle snapshots particles_*.vtu indexed by particles.pvd, and in a distributed run
// balance.csv (each rank's work over time); and what a checkpoint keeps
// of them, so that a resumed run continues every file bit for bit.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sph/distributed/decomposition.hpp>
#include <sph/sph.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "metrics.hpp"
#include "options.hpp"
#include "scene.hpp"

namespace dambreak {

class Recorder {
 public:
  /// The probes of o's scene (in the half model a probe beyond the symmetry plane reads its
  /// mirror image: the flow is symmetric) and the output paths in o.out. writes: this process
  /// writes gauges.csv, pressure.csv and particles.pvd (in a distributed run rank 0 alone; every
  /// rank reads the probes, which is collective, and writes its piece of each snapshot).
  explicit Recorder(const Options& o, bool writes = true)
      : writes_(writes),
        scene_(o.scene),
        gauges_path_(std::filesystem::path(o.out) / "gauges.csv"),
        pressure_path_(std::filesystem::path(o.out) / "pressure.csv"),
        out_(o.out),
        gauges_(o.scene.gauges),
        sensors_(o.scene.sensors),
        pvd_(std::filesystem::path(o.out) / "particles.pvd") {
    heights_.columns.resize(gauges_.size());
    pressures_.columns.resize(sensors_.size());
    windows_.assign(sensors_.size(), sph::TimeWindowMean(o.scene.sensor_window));
    if (o.half) {
      const double plane = o.scene.tank[1] / 2;
      for (auto& gg : gauges_) gg.y = std::min(gg.y, 2 * plane - gg.y);
      for (auto& sn : sensors_) {
        if (sn.position[1] > plane) {
          sn.position[1] = 2 * plane - sn.position[1];
          sn.normal[1] = -sn.normal[1];
        }
      }
    }
  }

  /// New gauges.csv and pressure.csv with their header rows; throws std::runtime_error
  /// naming the file that cannot be created.
  void start() {
    if (!writes_) return;
    gauges_file_.open(gauges_path_);
    pressure_file_.open(pressure_path_);
    check_open();
    gauges_file_ << 't';
    for (const auto& gg : scene_.gauges) gauges_file_ << ',' << gg.name;
    gauges_file_ << '\n';
    pressure_file_ << 't';
    for (const auto& sn : scene_.sensors) pressure_file_ << ',' << sn.name;
    pressure_file_ << '\n';
  }

  /// Reads what a checkpoint holds of the outputs (written by save); touches no file.
  void read(sph::StateReader& in) {
    std::vector<std::pair<double, std::string>> entries;
    const auto count = in.value<std::uint64_t>("snapshot count");
    for (std::uint64_t k = 0; k < count; ++k) {
      const double t = in.value<double>("snapshot time");
      entries.emplace_back(t, in.text("snapshot file"));
    }
    pvd_ = sph::PvdWriter(out_ / "particles.pvd", std::move(entries));
    gauges_bytes_ = in.value<std::uint64_t>("gauges.csv size");
    pressure_bytes_ = in.value<std::uint64_t>("pressure.csv size");
    heights_.t = in.values_up_to<double>(std::size_t(-1), "gauge times");
    for (auto& c : heights_.columns) in.values(c, heights_.t.size(), "gauge series");
    pressures_.t = in.values_up_to<double>(std::size_t(-1), "pressure times");
    for (auto& c : pressures_.columns) in.values(c, pressures_.t.size(), "pressure series");
    for (auto& w : windows_) w.load(in);
  }

  /// After read(): cuts gauges.csv and pressure.csv back to their size at the checkpoint (rows
  /// written after it are written again) and appends from there.
  void reopen(const std::string& checkpoint) {
    namespace fs = std::filesystem;
    for (const auto& [file, bytes] :
         {std::pair{gauges_path_, gauges_bytes_}, std::pair{pressure_path_, pressure_bytes_}}) {
      std::error_code ec;
      const auto size = fs::file_size(file, ec);
      if (ec || size < bytes) {
        throw sph::checkpoint_error("sph-dambreak: " + file.string() + " must hold the " +
                                    std::to_string(bytes) +
                                    " bytes written before the checkpoint " + checkpoint +
                                    " (resume in the folder the run wrote)");
      }
      fs::resize_file(file, bytes);
    }
    gauges_file_.open(gauges_path_, std::ios::app);
    pressure_file_.open(pressure_path_, std::ios::app);
    check_open();
  }

  /// Writes what read() reads back: the snapshot list, the sizes of the CSV files and the
  /// series so far.
  void save(sph::StateWriter& w) {
    flush();
    w.value(std::uint64_t(pvd_.entries().size()));
    for (const auto& [t, file] : pvd_.entries()) {
      w.value(t);
      w.text(file);
    }
    w.value(std::uint64_t(gauges_file_.tellp()));
    w.value(std::uint64_t(pressure_file_.tellp()));
    w.values(heights_.t);
    for (const auto& c : heights_.columns) w.values(c);
    w.values(pressures_.t);
    for (const auto& c : pressures_.columns) w.values(c);
    for (const auto& window : windows_) window.save(w);
  }

  /// With a sensor time window (the scene's run.sensor_window > 0): reads every sensor at the
  /// solver's time, for the window means that sample() writes. Called after every step, and at
  /// the start, on every rank (the reading is collective); without a window it does nothing.
  template <class Solver>
  void read_sensors(const Solver& s) {
    if (scene_.sensor_window <= 0) return;
    for (std::size_t k = 0; k < sensors_.size(); ++k) windows_[k].add(s.time(), sensor(s, k));
  }

  /// A row of gauges.csv and of pressure.csv at the solver's time: the water height at each
  /// gauge (sph::water_height up to the top of the tank) and the pressure at each sensor
  /// (sph::wall_pressure), or with a sensor time window its mean over the window
  /// (sph::TimeWindowMean of the readings read_sensors took, the last at this time).
  template <class Solver>
  void sample(const Solver& s) {
    const double t = s.time();
    gauges_file_ << t;
    heights_.t.push_back(t);
    for (std::size_t k = 0; k < gauges_.size(); ++k) {
      const Eigen::Vector3d foot(gauges_[k].x, gauges_[k].y, 0.0);
      const double hgt = sph::water_height(s, foot, scene_.tank[2]);
      gauges_file_ << ',' << hgt;
      heights_.columns[k].push_back(hgt);
    }
    gauges_file_ << '\n';
    pressure_file_ << t;
    pressures_.t.push_back(t);
    for (std::size_t k = 0; k < sensors_.size(); ++k) {
      const double pk = scene_.sensor_window > 0 ? windows_[k].mean() : sensor(s, k);
      pressure_file_ << ',' << pk;
      pressures_.columns[k].push_back(pk);
    }
    pressure_file_ << '\n';
    if constexpr (Solver::distributed) {
      // balance.csv: how evenly the ranks shared the last step's work (every rank knows it)
      const auto& part = s.partition();
      if (writes_) {
        if (!balance_file_.is_open()) {
          balance_file_.open(out_ / "balance.csv");
          balance_file_ << "t,rebalances,imbalance";
          for (int r = 0; r < part.ranks(); ++r) balance_file_ << ",work" << r;
          balance_file_ << '\n';
        }
        balance_file_ << t << ',' << part.rebalances() << ','
                      << sph::distributed::imbalance(part.work_per_rank());
        for (const double w : part.work_per_rank()) balance_file_ << ',' << w;
        balance_file_ << '\n' << std::flush;
      }
    }
    // On disk at once: a killed run keeps every sample taken, and `tail -f` shows progress.
    flush();
  }

  /// Snapshot particles_<index>.vtu of every particle (velocity, density, pressure, kind:
  /// 0 fluid, 1 boundary), added to particles.pvd.
  template <class Solver>
  void snapshot(const Solver& s, int index) {
    std::vector<float> pos, vel, rho, p, kind;
    pos.reserve(3 * s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!s.partition().owned(i)) continue;  // a halo copy: its owner writes it
      const auto x = s.position(i), v = s.velocity(i);
      for (int d = 0; d < 3; ++d) {
        pos.push_back(float(x[d]));
        vel.push_back(float(v[d]));
      }
      rho.push_back(float(s.density(i)));
      p.push_back(float(s.pressure(i)));
      kind.push_back(s.is_fluid(i) ? 0.0f : 1.0f);
    }
    char name[64];
    std::snprintf(name, sizeof name, "particles_%05d.vtu", index);
    const std::vector<sph::VtkField> fields{
        {"velocity", 3, vel}, {"density", 1, rho}, {"pressure", 1, p}, {"kind", 1, kind}};
    if constexpr (!Solver::distributed) {
      sph::write_vtu(out_ / name, pos, fields);
      pvd_.add(s.time(), name);
    } else {
      // one piece per rank, and rank 0 writes their index (.pvtu) once every piece is there
      const auto& part = s.partition();
      auto piece = [&](int rank) {
        char piece_name[80];
        std::snprintf(piece_name, sizeof piece_name, "particles_%05d_%d.vtu", index, rank);
        return std::string(piece_name);
      };
      sph::write_vtu(out_ / piece(part.rank()), pos, fields);
      part.synchronise();
      if (!writes_) {
        last_snapshot_ = s.time();  // what rank 0's collection says, so that all ranks agree
        return;
      }
      std::vector<std::string> pieces;
      for (int r = 0; r < part.ranks(); ++r) pieces.push_back(piece(r));
      std::snprintf(name, sizeof name, "particles_%05d.pvtu", index);
      sph::write_pvtu(out_ / name, pieces,
                      {{"velocity", 3}, {"density", 1}, {"pressure", 1}, {"kind", 1}});
      pvd_.add(s.time(), name);
    }
  }

  /// Writes the buffered rows to gauges.csv and pressure.csv; throws std::runtime_error
  /// naming the file when a write failed (disk full): a run never goes on, or reports
  /// success, with rows missing. (The file may then end inside a row; --resume from the last
  /// checkpoint cuts it back to the checkpoint's length.)
  void flush() {
    if (!writes_) return;
    for (auto [file, path] :
         {std::pair{&gauges_file_, &gauges_path_}, std::pair{&pressure_file_, &pressure_path_}}) {
      file->flush();
      if (!*file) {
        throw std::runtime_error("writing " + path->string() + " failed (disk full?)");
      }
    }
  }

  /// Whether the last sample (snapshot) was taken before time t, or none was.
  bool sample_before(double t) const { return heights_.t.empty() || heights_.t.back() < t; }
  bool snapshot_before(double t) const {
    if (!writes_) return !last_snapshot_ || *last_snapshot_ < t;
    return pvd_.entries().empty() || pvd_.entries().back().first < t;
  }

  const Series& heights() const { return heights_; }
  const Series& pressures() const { return pressures_; }

 private:
  /// Sensor k's reading now (sph::wall_pressure over its face; collective).
  template <class Solver>
  double sensor(const Solver& s, std::size_t k) const {
    const Point& x = sensors_[k].position;
    const Point& n = sensors_[k].normal;
    sph::WallPressureSettings reading = sensor_reading_;
    reading.face_diameter = sensors_[k].face_diameter;
    return sph::wall_pressure(s, Eigen::Vector3d(x[0], x[1], x[2]),
                              Eigen::Vector3d(n[0], n[1], n[2]), reading);
  }

  /// Throws std::runtime_error naming gauges.csv or pressure.csv if it could not be opened.
  void check_open() const {
    for (auto [file, path] :
         {std::pair{&gauges_file_, &gauges_path_}, std::pair{&pressure_file_, &pressure_path_}}) {
      if (!file->is_open() || !*file) {
        throw std::runtime_error("cannot write " + path->string());
      }
    }
  }

  bool writes_;
  const Scene& scene_;
  std::filesystem::path gauges_path_, pressure_path_, out_;
  std::vector<Gauge> gauges_;                 // the probes as sampled (mirrored in the half model)
  sph::WallPressureSettings sensor_reading_;  // the library's defaults (run.json says them)
  std::vector<Sensor> sensors_;               // idem
  Series heights_, pressures_;
  std::vector<sph::TimeWindowMean> windows_;  // per sensor, with the scene's sensor_window
  std::ofstream gauges_file_, pressure_file_;
  std::ofstream balance_file_;  // balance.csv of a distributed run (rank 0)
  std::uint64_t gauges_bytes_ = 0, pressure_bytes_ = 0;  // at the checkpoint resumed from
  sph::PvdWriter pvd_;
  std::optional<double> last_snapshot_;  // time of the last snapshot, where pvd_ is not kept
};

}  // namespace dambreak
