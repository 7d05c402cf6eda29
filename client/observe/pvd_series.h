#pragma once
// A ParaView time series of a session: one .vtu per object per saved frame and a .pvd collection
// that lists them with their times (VTK's "Collection" file: <DataSet timestep part file>). Open
// the .pvd in ParaView and the time slider steps through the frames; every object is a part.
//
// The .pvd is rewritten (to a temporary file, then renamed) after every frame, so the series on
// disk is always complete and readable, also when the observer is killed mid-run.

#include "client/observe/scene_topology.h"

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace hvss::observe {

// Which cells each .vtu holds: the tetrahedra (ParaView shows their outer faces and can clip into
// the volume) or only the boundary triangles (about a sixth of the size).
enum class PvdCells { kVolume, kSurface };

struct FrameObject {
  const ObjectTopology* topology = nullptr;
  std::span<const double> positions;  // x0 y0 z0 x1 ..., m; as many as topology's rest positions
};

class PvdSeries {
 public:
  // Creates `dir` if needed. Files: dir/<stem>.pvd and dir/<stem>_<object>_<frame>.vtu.
  PvdSeries(std::filesystem::path dir, PvdCells cells, std::string stem = "session");

  // Writes the frame's .vtu files (positions, cells, and the point vector "displacement" from
  // the rest shape) and the updated .pvd. Throws MeshError / std::runtime_error on I/O failure.
  void add_frame(double time_s, std::span<const FrameObject> objects);

  std::size_t frames() const { return frames_; }
  std::filesystem::path pvd_path() const { return dir_ / (stem_ + ".pvd"); }
  const std::vector<std::filesystem::path>& last_frame_files() const { return last_files_; }

 private:
  struct Entry {
    double time_s;
    std::size_t part;
    std::string file;  // relative to dir_
  };
  void write_collection() const;

  std::filesystem::path dir_;
  PvdCells cells_;
  std::string stem_;
  std::size_t frames_ = 0;
  std::vector<Entry> entries_;
  std::vector<std::filesystem::path> last_files_;
  std::vector<double> displacement_;  // reused
};

}  // namespace hvss::observe
