// The paper's Fig. 8 as SVG from eval-track's CSV files (track-plot).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "lab/commands.hpp"
#include "lab/track_range.hpp"

namespace sh::lab {

namespace fs = std::filesystem;

void add_track_plot(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("track-plot",
                         "The paper's Fig. 8 as SVG: fraction of frames whose maximum joint error is below x mm, one "
                         "curve per eval-track CSV");
  auto csvs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto title = std::make_shared<std::string>();
  cmd->add_option("CSV", *csvs, "eval-track --csv files; the legend is each file's name")->required();
  cmd->add_option("-o,--out", *out, "SVG to write")->required();
  cmd->add_option("--title", *title, "Title above the plot");
  cmd->callback([=] {
    std::size_t longest = 0;
    for (const std::string& csv : *csvs) longest = std::max(longest, fs::path(csv).stem().string().size());
    const int right = 50 + 7 * static_cast<int>(longest);  // legend: about 7 px per character
    const int w = 440 + right, h = 420, left = 60, top = 40, bottom = 50;
    const int pw = w - left - right, ph = h - top - bottom;
    auto px = [&](double x) { return left + pw * (x - kLowMm) / (kHighMm - kLowMm); };
    auto py = [&](double y) { return top + ph * (1 - y); };
    std::ostringstream svg;
    svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
        << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
    svg << "<text x='" << left << "' y='24' font-size='14'>" << *title << "</text>\n";
    for (int x = kLowMm; x <= kHighMm; x += 5)
      svg << "<line x1='" << px(x) << "' y1='" << py(0) << "' x2='" << px(x) << "' y2='" << py(1)
          << "' stroke='#ddd'/><text x='" << px(x) - 8 << "' y='" << py(0) + 18 << "'>" << x << "</text>\n";
    for (int k = 0; k <= 10; k += 2)
      svg << "<line x1='" << px(kLowMm) << "' y1='" << py(k / 10.0) << "' x2='" << px(kHighMm) << "' y2='"
          << py(k / 10.0) << "' stroke='#ddd'/><text x='" << left - 30 << "' y='" << py(k / 10.0) + 4 << "'>"
          << k / 10.0 << "</text>\n";
    svg << "<text x='" << left + pw / 2 - 80 << "' y='" << h - 12 << "'>maximum joint error threshold (mm)</text>\n";
    svg << "<text x='14' y='" << top + ph / 2 + 60 << "' transform='rotate(-90 14 " << top + ph / 2 + 60
        << ")'>fraction of frames</text>\n";
    static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                    "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
    for (std::size_t c = 0; c < csvs->size(); ++c) {
      std::ifstream in((*csvs)[c]);
      if (!in) throw Error("cannot read '" + (*csvs)[c] + "'");
      std::string line;
      std::getline(in, line);
      if (line.rfind("threshold_mm,frames_below", 0) != 0) throw Error("'" + (*csvs)[c] + "' is not an eval-track CSV");
      std::ostringstream points;
      int count = 0;
      while (std::getline(in, line)) {
        double x = 0, y = 0;
        char comma = 0;
        std::istringstream row(line);
        if (!(row >> x >> comma >> y) || comma != ',') throw Error("'" + (*csvs)[c] + "': bad row '" + line + "'");
        points << px(x) << ',' << py(y) << ' ';
        ++count;
      }
      if (count == 0) throw Error("'" + (*csvs)[c] + "' has no rows");
      const char* colour = colours[c % 8];
      svg << "<polyline fill='none' stroke-width='2' stroke='" << colour << "' points='" << points.str() << "'/>\n";
      svg << "<line x1='" << w - right + 10 << "' y1='" << top + 10 + 20 * c << "' x2='" << w - right + 30 << "' y2='"
          << top + 10 + 20 * c << "' stroke-width='2' stroke='" << colour << "'/><text x='" << w - right + 36 << "' y='"
          << top + 14 + 20 * c << "'>" << fs::path((*csvs)[c]).stem().string() << "</text>\n";
    }
    svg << "</svg>\n";
    std::ofstream file(*out);
    if (!file || !(file << svg.str())) throw Error("cannot write '" + *out + "'");
    std::printf("wrote %s\n", out->c_str());
  });
}

}  // namespace sh::lab
