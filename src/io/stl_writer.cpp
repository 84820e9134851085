// ASCII STL output and input.
#include "auger/io/stl_writer.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"

namespace auger::io {

void write_ascii_stl(const std::filesystem::path& path, const std::string& solid_name, const std::vector<double>& xyz,
                     const std::vector<std::array<std::size_t, 3>>& triangles) {
  const std::size_t vertices = xyz.size() / 3;
  std::string out;
  out.reserve(256 * triangles.size() + 64);
  out += "solid " + solid_name + "\n";
  char line[160];
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (std::size_t v : tri) {
      if (v >= vertices)
        throw Error("STL output '" + path.string() + "': triangle " + std::to_string(t) + " names vertex " +
                    std::to_string(v) + " of " + std::to_string(vertices));
    }
    const double* a = &xyz[3 * tri[0]];
    const double* b = &xyz[3 * tri[1]];
    const double* c = &xyz[3 * tri[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.0) || !std::isfinite(len))
      throw Error("STL output '" + path.string() + "': triangle " + std::to_string(t) + " has no area (no normal)");
    for (double& x : n) x /= len;
    std::snprintf(line, sizeof line, "  facet normal %.9g %.9g %.9g\n    outer loop\n", n[0], n[1], n[2]);
    out += line;
    for (const double* p : {a, b, c}) {
      std::snprintf(line, sizeof line, "      vertex %.17g %.17g %.17g\n", p[0], p[1], p[2]);
      out += line;
    }
    out += "    endloop\n  endfacet\n";
  }
  out += "endsolid " + solid_name + "\n";
  write_file_atomic(path, out);
}

StlSolid read_ascii_stl(const std::filesystem::path& path) {
  const std::string text = read_file(path, std::size_t{1} << 30);
  std::istringstream in(text);
  StlSolid solid;
  std::string line;
  std::size_t number = 0;
  auto fail = [&](const std::string& what) {
    throw InputError("STL file '" + path.string() + "' line " + std::to_string(number), what,
                     "write an ASCII STL: solid NAME, facet normal / outer loop / 3 vertex / endloop / endfacet, "
                     "endsolid");
  };
  auto numbers = [&](std::istringstream& words, std::array<double, 3>& v) {
    for (double& x : v) {
      if (!(words >> x) || !std::isfinite(x)) fail("a coordinate that is not a finite number: '" + line + "'");
    }
  };
  enum class State { start, in_solid, facet, loop, end_facet, done } state = State::start;
  int vertex_count = 0;
  StlFacet facet;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream words(line);
    std::string key;
    if (!(words >> key)) continue;  // blank line
    if (state == State::start && key == "solid") {
      std::getline(words >> std::ws, solid.name);
      state = State::in_solid;
    } else if (state == State::in_solid && key == "facet") {
      std::string normal_word;
      if (!(words >> normal_word) || normal_word != "normal") fail("'facet' without 'normal'");
      numbers(words, facet.normal);
      state = State::facet;
    } else if (state == State::in_solid && key == "endsolid") {
      state = State::done;
    } else if (state == State::facet && key == "outer") {
      vertex_count = 0;
      state = State::loop;
    } else if (state == State::loop && key == "vertex") {
      if (vertex_count == 3) fail("a facet with more than three vertices");
      numbers(words, facet.vertex[static_cast<std::size_t>(vertex_count++)]);
    } else if (state == State::loop && key == "endloop") {
      if (vertex_count != 3) fail("a facet with " + std::to_string(vertex_count) + " vertices");
      state = State::end_facet;
    } else if (state == State::end_facet && key == "endfacet") {
      solid.facets.push_back(facet);
      state = State::in_solid;
    } else if (state == State::done) {
      fail("text after 'endsolid': '" + line + "'");
    } else {
      fail("unexpected '" + key + "'");
    }
  }
  if (state != State::done) {
    ++number;
    fail("the file ends before 'endsolid'");
  }
  return solid;
}

}  // namespace auger::io
