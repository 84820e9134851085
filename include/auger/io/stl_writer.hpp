#pragma once
// ASCII STL (the format LIGGGHTS' fix mesh/surface reads): one `solid` of facets, each with its unit normal and
// three vertices. Written whole or not at all; the reader is the check of what was written (tests, tools).
#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace auger::io {

/// Writes `triangles` (vertex indices into `xyz`, x y z per vertex) as the ASCII STL solid `solid_name`; each
/// facet's normal is the unit (b − a) × (c − a) of its vertices a, b, c (counter-clockwise seen from the side it
/// points to). Vertices are written with 17 significant digits (round trip exact). Throws Error for an index out
/// of range or a degenerate triangle (zero area: no normal), IoError when the file cannot be written.
void write_ascii_stl(const std::filesystem::path& path, const std::string& solid_name, const std::vector<double>& xyz,
                     const std::vector<std::array<std::size_t, 3>>& triangles);

struct StlFacet {
  std::array<double, 3> normal{};
  std::array<std::array<double, 3>, 3> vertex{};
};

struct StlSolid {
  std::string name;
  std::vector<StlFacet> facets;
};

/// Reads an ASCII STL file with one solid. Throws IoError (missing, unreadable) or InputError naming the line
/// (a keyword out of place, a number that does not parse, a facet without three vertices, no `endsolid`).
StlSolid read_ascii_stl(const std::filesystem::path& path);

}  // namespace auger::io
