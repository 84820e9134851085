#pragma once
// VTK XML output (ParaView-readable): particles as poly-vertex .vtp files with point fields, surfaces as
// triangle .vtp files, and .pvd collections that tie frames to times. All writes are atomic.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace auger::io {

/// A per-point field: `components` values per point (1 scalar, 3 vector), point-major.
struct PointField {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

/// Writes n points (xyz interleaved, size 3n) with fields to a binary-appended VTK XML PolyData file.
void write_points_vtp(const std::filesystem::path& path, const std::vector<double>& xyz,
                      const std::vector<PointField>& fields);

/// Writes a triangle surface: vertices (xyz interleaved) and triangles (three vertex indices each).
void write_triangles_vtp(const std::filesystem::path& path, const std::vector<double>& xyz,
                         const std::vector<std::array<std::size_t, 3>>& triangles,
                         const std::vector<PointField>& fields = {});

struct PvdEntry {
  double time_s = 0;
  std::string file;  ///< relative to the .pvd file
  int part = 0;
};
/// Writes a ParaView collection file listing frames.
void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries);

/// Reads back the points and named fields of a .vtp written by write_points_vtp (for tests and restart checks).
struct VtpContents {
  std::vector<double> xyz;
  std::vector<PointField> fields;
  std::size_t n_triangles = 0;
};
VtpContents read_vtp(const std::filesystem::path& path);

/// Reads back the vertices and triangles of a .vtp written by write_triangles_vtp (polygons that are not triangles
/// are refused with IoError).
struct VtpTriangles {
  std::vector<double> xyz;  ///< xyz interleaved
  std::vector<std::array<std::size_t, 3>> triangles;
};
VtpTriangles read_triangles_vtp(const std::filesystem::path& path);

}  // namespace auger::io
