#include "client/observe/pvd_series.h"

#include "common/mesh/mesh_writer.h"

#include <fmt/format.h>

#include <cctype>
#include <fstream>
#include <stdexcept>

namespace hvss::observe {
namespace {

// Object names come from the scene file: keep file names portable.
std::string file_safe(const std::string& name) {
  std::string out;
  for (const char c : name) {
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  }
  return out.empty() ? std::string("object") : out;
}

// Attribute values are file names and object names: escape what XML needs.
std::string xml_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

PvdSeries::PvdSeries(std::filesystem::path dir, PvdCells cells, std::string stem)
    : dir_(std::move(dir)), cells_(cells), stem_(std::move(stem)) {
  std::filesystem::create_directories(dir_);
}

void PvdSeries::add_frame(double time_s, std::span<const FrameObject> objects) {
  last_files_.clear();
  for (std::size_t part = 0; part < objects.size(); ++part) {
    const FrameObject& o = objects[part];
    if (!o.topology || o.positions.size() != o.topology->rest_positions.size()) {
      throw std::runtime_error("PvdSeries: frame object without matching topology");
    }
    displacement_.resize(o.positions.size());
    for (std::size_t i = 0; i < o.positions.size(); ++i) {
      displacement_[i] = o.positions[i] - o.topology->rest_positions[i];
    }
    mesh::VtuPiece piece;
    piece.positions = o.positions;
    if (cells_ == PvdCells::kVolume) {
      piece.tets = o.topology->tets;
    } else {
      piece.triangles = o.topology->surface;
    }
    piece.displacement = displacement_;
    const std::string file =
        fmt::format("{}_{}_{:06}.vtu", stem_, file_safe(o.topology->name), frames_);
    mesh::write_vtu(piece, dir_ / file);
    entries_.push_back({time_s, part, file});
    last_files_.push_back(dir_ / file);
  }
  ++frames_;
  write_collection();
}

void PvdSeries::write_collection() const {
  std::string text =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "<Collection>\n";
  for (const Entry& e : entries_) {
    text += fmt::format("<DataSet timestep=\"{}\" group=\"\" part=\"{}\" file=\"{}\"/>\n", e.time_s,
                        e.part, xml_escape(e.file));
  }
  text += "</Collection>\n</VTKFile>\n";
  const auto tmp = dir_ / (stem_ + ".pvd.tmp");
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    os << text;
    os.close();
    if (!os) throw std::runtime_error(tmp.string() + ": cannot write");
  }
  std::filesystem::rename(tmp, pvd_path());  // readers never see a half-written collection
}

}  // namespace hvss::observe
