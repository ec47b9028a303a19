// bound_ratio.png: each controller's error over the bound's, per condition,
// as a heat map (boxes, which also draw a single row) drawn by gnuplot from a data file beside it (plot_data/).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "recoil/core/number_text.hpp"

#include "bound_figure.hpp"

namespace recoil::bound {

namespace fs = std::filesystem;

namespace {

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// A tic label is a format and a quoted string: '%' and '\'' doubled.
std::string tic(const std::string& label) {
  std::string out;
  for (char ch : label) out += ch == '%' ? std::string("%%") : ch == '\'' ? std::string("''") : std::string(1, ch);
  return "'" + out + "'";
}

}  // namespace

std::string write_ratio_plot(const std::string& out_dir, const std::string& metric, const std::vector<std::string>& rows,
                             const std::vector<std::string>& columns, const std::vector<std::vector<double>>& ratio,
                             const std::vector<std::vector<int>>& lost) {
  const fs::path data_dir = fs::path(out_dir) / "plot_data";
  fs::create_directories(data_dir);
  const std::string png = (fs::path(out_dir) / "bound_ratio.png").string();
  const fs::path data = data_dir / "bound_ratio.dat";
  {
    std::ofstream out(data);
    out << "# column row ratio label (a controller's " << metric << " over the bound's)\n";
    for (size_t r = 0; r < rows.size(); ++r)
      for (size_t c = 0; c < columns.size(); ++c) {
        const double v = ratio[r][c];
        std::string label = std::isnan(v) ? "—" : number_text(v, NumberFormat::fixed(v < 10 ? 2 : 0));
        if (lost[r][c]) label += "\\n✗ " + std::to_string(lost[r][c]);
        // No ratio (NaN): gnuplot leaves the box out, the label "—" stays.
        out << c << ' ' << r << ' ';
        if (std::isnan(v))
          out << "NaN";
        else
          out << (std::isfinite(v) ? std::clamp(v, 1.0, 1000.0) : 1000.0);
        out << " \"" << label << "\"\n";
      }
  }
  std::ostringstream g;
  const size_t width = 260 + 110 * columns.size(), height = 160 + 34 * rows.size();
  g << "set terminal pngcairo size " << width << "," << height << " font 'Sans,10'\nset output " << quoted(png) << "\n"
    << "set title " << quoted(metric + " of each controller over the bound (1 = the bound); ✗ lost episodes")
    << " noenhanced\nset logscale cb\nset cbrange [1:100]\n"
    << "set palette defined (0 '#1a9850', 1 '#fee08b', 2 '#d73027')\nset cblabel '× the bound' noenhanced\n"
    << "set xrange [-0.5:" << columns.size() - 0.5 << "]\nset yrange [" << rows.size() - 0.5 << ":-0.5]\n"
    << "set xtics rotate by -30 left noenhanced (";
  for (size_t c = 0; c < columns.size(); ++c) g << (c ? ", " : "") << tic(columns[c]) << ' ' << c;
  g << ")\nset ytics noenhanced (";
  for (size_t r = 0; r < rows.size(); ++r) g << (r ? ", " : "") << tic(rows[r]) << ' ' << r;
  g << ")\nset tics scale 0\nunset key\nset lmargin at screen " << 220.0 / width << "\n"
    << "plot " << quoted(data.string()) << " using 1:2:(0.5):(0.5):3 with boxxyerror fs solid noborder fc palette, '' using 1:2:4 with labels font 'Sans,9' noenhanced\n";
  const fs::path script = data_dir / "bound_ratio.gp";
  std::ofstream(script) << g.str();
  const fs::path log = data_dir / "gnuplot.log";
  const std::string command = "gnuplot " + quoted(script.string()) + " 2> " + quoted(log.string());
  if (std::system(command.c_str()) != 0 || !fs::exists(png) || fs::file_size(png) == 0) {
    std::error_code ec;
    fs::remove(png, ec);
    throw std::runtime_error("gnuplot failed on " + script.string() + " (see " + log.string() + ")");
  }
  return png;
}

}  // namespace recoil::bound
