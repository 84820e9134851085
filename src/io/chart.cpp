#include "auger/io/chart.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/csv.hpp"

extern char** environ;

namespace auger::io {

namespace fs = std::filesystem;

namespace {

std::string quote(const std::string& s) {  // gnuplot single-quoted string: '' escapes a quote
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out + "'";
}

std::string num(double v) { return format_double(v); }

class ScratchDir {
 public:
  ScratchDir() : path_(unique_name()) { fs::create_directories(path_); }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  static fs::path unique_name() {
    std::random_device rd;
    return fs::temp_directory_path() / ("auger-chart-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
  }

  fs::path path_;
};

std::optional<fs::path> find_gnuplot() {
  const char* p = std::getenv("PATH");
  std::string path = p ? p : "/usr/bin:/bin";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    fs::path cand = fs::path(dir) / "gnuplot";
    if (::access(cand.c_str(), X_OK) == 0) return cand;
  }
  return std::nullopt;
}

void run_gnuplot(const std::string& script, const fs::path& png, const ScratchDir& scratch) {
  const auto gp = find_gnuplot();
  if (!gp)
    throw IoError("cannot draw '" + png.string() + "': gnuplot is not installed (fix: apt-get install gnuplot-nox)");
  const fs::path script_path = scratch.path() / "chart.gp";
  const fs::path tmp_png = scratch.path() / "chart.png";
  std::string full = script;
  const std::string marker = "__OUTPUT__";
  for (std::size_t pos; (pos = full.find(marker)) != std::string::npos;) full.replace(pos, marker.size(), quote(tmp_png.string()));
  {
    std::ofstream out(script_path);
    out << full;
  }
  const fs::path log = scratch.path() / "gnuplot.log";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  std::string prog = gp->string(), arg = script_path.string();
  char* argv[] = {prog.data(), arg.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, prog.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw IoError("cannot start gnuplot for '" + png.string() + "'");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw IoError("lost the gnuplot process drawing '" + png.string() + "'");
  }
  std::error_code ec;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !fs::exists(tmp_png, ec)) {
    std::string msg;
    try {
      msg = read_file(log, 1 << 16);
    } catch (const Error&) {
    }
    throw IoError("gnuplot failed drawing '" + png.string() + "': " + msg);
  }
  write_file_atomic(png, read_file(tmp_png, 64u << 20));
}

std::string header(int w, int h, const std::string& title) {
  std::ostringstream s;
  s << "set terminal pngcairo noenhanced font 'DejaVu Sans,11' size " << w << "," << h << "\n"
    << "set output __OUTPUT__\n"
    << "set title " << quote(title) << "\n"
    << "set grid lc rgb '#dddddd'\n"
    << "set key outside bottom center horizontal\n"
    << "set datafile separator ','\n";
  return s.str();
}

void write_data(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
  if (!out) throw IoError("cannot write chart data to '" + p.string() + "'");
}

}  // namespace

bool chart_renderer_available() { return find_gnuplot().has_value(); }

void render_png(const XYChart& chart, const fs::path& png, int width, int height) {
  ScratchDir scratch;
  std::ostringstream gp;
  gp << header(width, height, chart.title) << "set xlabel " << quote(chart.x_label) << "\nset ylabel "
     << quote(chart.y_label) << "\n";
  if (chart.equal_axes) {
    double lo = 1e300, hi = -1e300;
    for (const auto& s : chart.series)
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        lo = std::min({lo, s.x[i], s.y[i]});
        hi = std::max({hi, s.x[i], s.y[i]});
      }
    const double pad = 0.05 * (hi - lo + 1e-12);
    gp << "set size square\nset xrange [" << num(lo - pad) << ":" << num(hi + pad) << "]\nset yrange [" << num(lo - pad)
       << ":" << num(hi + pad) << "]\n";
  }
  std::vector<std::string> plots;
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const auto& s = chart.series[k];
    std::ostringstream d;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      d << num(s.x[i]) << "," << num(s.y[i]);
      if (s.style == SeriesStyle::ErrorBars) d << "," << num(i < s.y_error.size() ? s.y_error[i] : 0.0);
      d << "\n";
    }
    const fs::path data = scratch.path() / ("s" + std::to_string(k) + ".csv");
    write_data(data, d.str());
    std::string with;
    switch (s.style) {
      case SeriesStyle::Points: with = "using 1:2 with points pt 7 ps 1.2"; break;
      case SeriesStyle::Lines: with = "using 1:2 with lines lw 2"; break;
      case SeriesStyle::LinesPoints: with = "using 1:2 with linespoints lw 2 pt 7"; break;
      case SeriesStyle::ErrorBars: with = "using 1:2:3 with yerrorbars pt 7 ps 1.2"; break;
    }
    plots.push_back(quote(data.string()) + " " + with + " title " + quote(s.label));
  }
  for (const auto& l : chart.lines) {
    if (l.horizontal) plots.push_back(num(l.value) + " with lines dt 2 lw 2 title " + quote(l.label));
    else gp << "set arrow from " << num(l.value) << ", graph 0 to " << num(l.value) << ", graph 1 nohead dt 2 lw 2\n";
  }
  if (chart.equal_axes) plots.push_back("x with lines lc rgb '#888888' dt 3 title 'y = x'");
  if (plots.empty()) throw Error("render_png: chart '" + chart.title + "' has no data");
  gp << "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) gp << (i ? ", \\\n     " : "") << plots[i];
  gp << "\n";
  run_gnuplot(gp.str(), png, scratch);
}

void render_png(const BarChart& chart, const fs::path& png, int width, int height) {
  if (chart.values.size() != chart.categories.size() || chart.values.empty())
    throw Error("render_png: bar chart '" + chart.title + "' needs one value per category");
  ScratchDir scratch;
  std::ostringstream d;
  const std::size_t n = chart.values.size();
  for (std::size_t i = 0; i < n; ++i) {
    const bool hi = i < chart.highlight.size() && chart.highlight[i];
    // y position counts down so the first category is drawn at the top
    d << num(static_cast<double>(n - i)) << "," << num(chart.values[i]) << "," << (hi ? 1 : 0) << ","
      << csv_escape(chart.categories[i]) << "\n";
  }
  const fs::path data = scratch.path() / "bars.csv";
  write_data(data, d.str());
  std::ostringstream gp;
  gp << header(width, height, chart.title) << "set xlabel " << quote(chart.value_label) << "\n"
     << "set yrange [0.3:" << num(static_cast<double>(n) + 0.7) << "]\n"
     << "set ytics (";
  for (std::size_t i = 0; i < n; ++i) gp << (i ? ", " : "") << quote(chart.categories[i]) << " " << (n - i);
  gp << ")\nset style fill solid 0.8 border -1\n";
  double lo = 0, hi = 0;
  for (double v : chart.values) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  for (const auto& l : chart.lines) {
    lo = std::min(lo, l.value);
    hi = std::max(hi, l.value);
  }
  const double pad = 0.08 * (hi - lo + 1e-12);
  gp << "set xrange [" << num(lo - (lo < 0 ? pad : 0)) << ":" << num(hi + pad) << "]\n";
  const std::string f = quote(data.string());
  gp << "plot " << f << " using (($3==1)?($2/2):1/0):1:(abs($2)/2):(0.35) with boxxyerror lc rgb '#c0392b' title "
     << quote(chart.highlight_label) << ", \\\n     " << f
     << " using (($3==0)?($2/2):1/0):1:(abs($2)/2):(0.35) with boxxyerror lc rgb '#7f8c8d' title "
     << quote(chart.normal_label);
  for (std::size_t k = 0; k < chart.lines.size(); ++k)
    gp << ", \\\n     '+' using (" << num(chart.lines[k].value) << "):(0.3+($0/100.0)*" << num(static_cast<double>(n) + 0.4)
       << ") with lines dt 2 lw 2 lc rgb '#2c3e50' title " << quote(chart.lines[k].label);
  gp << "\n";
  run_gnuplot(gp.str(), png, scratch);
}

void render_png(const SurfaceChart& chart, const fs::path& png, int width, int height) {
  const std::size_t nx = chart.x.size(), ny = chart.y.size();
  if (nx < 2 || ny < 2 || chart.z.size() != nx * ny)
    throw Error("render_png: surface chart '" + chart.title + "' needs a grid of at least 2 × 2 with nx·ny values");
  ScratchDir scratch;
  std::ostringstream d;
  for (std::size_t j = 0; j < ny; ++j) {
    for (std::size_t i = 0; i < nx; ++i) d << num(chart.x[i]) << " " << num(chart.y[j]) << " " << num(chart.z[j * nx + i]) << "\n";
    d << "\n";
  }
  const fs::path grid = scratch.path() / "grid.dat";
  write_data(grid, d.str());
  std::ostringstream gp;
  gp << header(width, height, chart.title) << "set xlabel " << quote(chart.x_label) << "\nset ylabel "
     << quote(chart.y_label) << "\nset cblabel " << quote(chart.z_label) << "\n"
     << "set datafile separator whitespace\n"
     << "set view map\nset pm3d map interpolate 2,2\nset palette rgbformulae 33,13,10\n"
     << "set contour base\nset cntrparam bspline\n";
  if (!chart.contour_levels.empty()) {
    gp << "set cntrparam levels discrete ";
    for (std::size_t i = 0; i < chart.contour_levels.size(); ++i) gp << (i ? "," : "") << num(chart.contour_levels[i]);
    gp << "\n";
  } else {
    gp << "set cntrparam levels auto 10\n";
  }
  gp << "set cntrlabel onecolor format '%.3g' font ',9' start 5 interval 40\n"
     << "set xrange [" << num(chart.x.front()) << ":" << num(chart.x.back()) << "]\n"
     << "set yrange [" << num(chart.y.front()) << ":" << num(chart.y.back()) << "]\n"
     << "set key outside bottom center horizontal\n";
  // Contour lines come from 'set contour' on the surface drawn without pm3d colouring.
  std::string plot = "splot " + quote(grid.string()) + " using 1:2:3 with pm3d notitle, " + quote(grid.string()) +
         " using 1:2:3 nosurface with lines lc rgb 'black' lw 1 notitle";
  if (!chart.markers.x.empty()) {
    std::ostringstream m;
    double zmax = -1e300;
    for (double z : chart.z) zmax = std::max(zmax, z);
    for (std::size_t i = 0; i < chart.markers.x.size(); ++i)
      m << num(chart.markers.x[i]) << " " << num(chart.markers.y[i]) << " " << num(zmax) << "\n";
    const fs::path mk = scratch.path() / "markers.dat";
    write_data(mk, m.str());
    plot += ", " + quote(mk.string()) + " using 1:2:3 with points pt 7 ps 1.6 lc rgb 'white' nocontour title " +
            quote(chart.markers.label) + ", " + quote(mk.string()) +
            " using 1:2:3 with points pt 6 ps 1.6 lc rgb 'black' nocontour notitle";
  }
  gp << plot << "\n";
  run_gnuplot(gp.str(), png, scratch);
}

}  // namespace auger::io
