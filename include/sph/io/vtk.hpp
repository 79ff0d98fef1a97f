#pragma once
/// \file
/// Particle output for ParaView: one VTK XML UnstructuredGrid (.vtu) file per snapshot, with
/// raw appended binary data, and a .pvd collection that indexes the snapshots by time.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sph/core/error.hpp>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace sph {

/// A named point field: `components` values per particle (1 scalar, 3 vector), float32.
struct VtkField {
  std::string name;           ///< field name shown in ParaView
  int components = 1;         ///< values per particle
  std::vector<float> values;  ///< components x particle count values, particle by particle
};

namespace detail {

/// Makes the file written to tmp (an ofstream, all its output done) the file at path: closes
/// it and renames it over path, so that path is never a torn file; if any write failed
/// (disk full), removes tmp and throws std::runtime_error naming path.
inline void commit_file(std::ofstream& out, const std::filesystem::path& tmp,
                        const std::filesystem::path& path, const std::string& what) {
  out.close();
  if (!out) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("sph: error writing " + what + " " + path.string() + " (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

/// path with ".tmp" appended: where a file is written before it replaces path.
inline std::filesystem::path temporary_for(const std::filesystem::path& path) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  return tmp;
}

}  // namespace detail

/// Writes particles (positions as 3 components per particle) and fields to path (through
/// path.tmp, renamed when complete: a failed or interrupted write leaves no torn file); throws
/// std::runtime_error naming path if it cannot be written.
inline void write_vtu(const std::filesystem::path& path, const std::vector<float>& positions,
                      const std::vector<VtkField>& fields) {
  const std::size_t n = positions.size() / 3;
  const std::filesystem::path tmp = detail::temporary_for(path);
  std::ofstream out(tmp, std::ios::binary);
  if (!out) throw std::runtime_error("sph: cannot write VTK file " + path.string());
  std::vector<std::pair<const void*, std::uint64_t>> blocks;
  std::vector<std::int32_t> connectivity(n), offsets(n);
  std::vector<std::uint8_t> types(n, 1);  // VTK_VERTEX
  for (std::size_t i = 0; i < n; ++i) {
    connectivity[i] = std::int32_t(i);
    offsets[i] = std::int32_t(i + 1);
  }
  std::uint64_t offset = 0;
  auto array = [&](const std::string& type, const std::string& name, int comps, const void* data,
                   std::uint64_t bytes) {
    out << "        <DataArray type=\"" << type << "\" Name=\"" << name
        << "\" NumberOfComponents=\"" << comps << "\" format=\"appended\" offset=\"" << offset
        << "\"/>\n";
    blocks.emplace_back(data, bytes);
    offset += bytes + sizeof(std::uint64_t);
  };
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
         "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
      << "      <PointData>\n";
  for (const auto& f : fields) {
    detail::require(f.values.size() == n * std::size_t(f.components), "VTK field " + f.name,
                    f.values.size(), "must hold components x particle count values");
    array("Float32", f.name, f.components, f.values.data(), f.values.size() * sizeof(float));
  }
  out << "      </PointData>\n      <Points>\n";
  array("Float32", "Points", 3, positions.data(), positions.size() * sizeof(float));
  out << "      </Points>\n      <Cells>\n";
  array("Int32", "connectivity", 1, connectivity.data(), n * sizeof(std::int32_t));
  array("Int32", "offsets", 1, offsets.data(), n * sizeof(std::int32_t));
  array("UInt8", "types", 1, types.data(), n * sizeof(std::uint8_t));
  out << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData "
         "encoding=\"raw\">\n_";
  for (const auto& [data, bytes] : blocks) {
    out.write(reinterpret_cast<const char*>(&bytes), sizeof(bytes));
    out.write(static_cast<const char*>(data), std::streamsize(bytes));
  }
  out << "\n  </AppendedData>\n</VTKFile>\n";
  detail::commit_file(out, tmp, path, "VTK file");
}

/// Writes the index of a snapshot in pieces (one .vtu per rank of a distributed run, written
/// by write_vtu with the same fields): a VTK XML PUnstructuredGrid (.pvtu) naming the pieces,
/// relative to its own folder, and the fields (name, components) every piece holds. Written
/// through path.tmp as write_vtu is; throws std::runtime_error naming path on failure.
inline void write_pvtu(const std::filesystem::path& path, const std::vector<std::string>& pieces,
                       const std::vector<std::pair<std::string, int>>& fields) {
  const std::filesystem::path tmp = detail::temporary_for(path);
  std::ofstream out(tmp);
  if (!out) throw std::runtime_error("sph: cannot write VTK file " + path.string());
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" "
         "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
         "  <PUnstructuredGrid GhostLevel=\"0\">\n    <PPointData>\n";
  for (const auto& [name, components] : fields) {
    out << "      <PDataArray type=\"Float32\" Name=\"" << name << "\" NumberOfComponents=\""
        << components << "\"/>\n";
  }
  out << "    </PPointData>\n    <PPoints>\n"
         "      <PDataArray type=\"Float32\" Name=\"Points\" NumberOfComponents=\"3\"/>\n"
         "    </PPoints>\n";
  for (const auto& piece : pieces) out << "    <Piece Source=\"" << piece << "\"/>\n";
  out << "  </PUnstructuredGrid>\n</VTKFile>\n";
  detail::commit_file(out, tmp, path, "VTK file");
}

/// Keeps a .pvd collection up to date: every add() rewrites the index, so a run stopped at any
/// point leaves a collection of the snapshots written so far.
class PvdWriter {
 public:
  /// A new, empty collection at path (written at the first add()).
  explicit PvdWriter(std::filesystem::path path) : path_(std::move(path)) {}

  /// Continues a collection whose first entries (time, file) were written before.
  PvdWriter(std::filesystem::path path, std::vector<std::pair<double, std::string>> entries)
      : path_(std::move(path)), entries_(std::move(entries)) {}

  /// The (time, file) entries so far.
  const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }

  /// Adds the snapshot file at time and rewrites the collection (ParaView resolves a relative
  /// file name from the folder of the .pvd), replacing it whole as write_vtu does; throws
  /// std::runtime_error naming it if it cannot be written.
  void add(double time, const std::string& file) {
    entries_.emplace_back(time, file);
    const std::filesystem::path tmp = detail::temporary_for(path_);
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("sph: cannot write VTK collection " + path_.string());
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
           "  <Collection>\n";
    for (const auto& [t, f] : entries_) {
      out << "    <DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << f << "\"/>\n";
    }
    out << "  </Collection>\n</VTKFile>\n";
    detail::commit_file(out, tmp, path_, "VTK collection");
  }

 private:
  std::filesystem::path path_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace sph
