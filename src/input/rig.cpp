#include "input/rig.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "core/error.hpp"

namespace sh {

void StereoRig::validate() const {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw Error("camera size " + std::to_string(width) + "x" + std::to_string(height) +
                " is out of range (16..8192 per side)");
  if (!(fx > 0.0f) || !(fy > 0.0f) || !std::isfinite(fx) || !std::isfinite(fy))
    throw Error("focal lengths must be positive; got fx = " + std::to_string(fx) + ", fy = " + std::to_string(fy));
  if (!std::isfinite(cx) || !std::isfinite(cy)) throw Error("principal point must be finite");
  if (!(baseline_mm > 0.0f) || !std::isfinite(baseline_mm))
    throw Error("baseline must be positive (mm); got " + std::to_string(baseline_mm));
}

std::string to_text(const StereoRig& rig) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "width = %d\nheight = %d\nfx = %.6f\nfy = %.6f\ncx = %.6f\ncy = %.6f\nbaseline_mm = %.6f\n", rig.width,
                rig.height, static_cast<double>(rig.fx), static_cast<double>(rig.fy), static_cast<double>(rig.cx),
                static_cast<double>(rig.cy), static_cast<double>(rig.baseline_mm));
  return buf;
}

namespace {

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

}  // namespace

StereoRig rig_from_text(const std::string& text, const std::string& where) {
  std::map<std::string, double> values;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    std::istringstream k(line.substr(0, eq == std::string::npos ? 0 : eq));
    std::istringstream v(eq == std::string::npos ? "" : line.substr(eq + 1));
    std::string name;
    double value = 0;
    std::string rest;
    if (!(k >> name) || !(v >> value) || (v >> rest))
      throw Error(where + ":" + std::to_string(number) + ": expected 'name = number', got '" + line + "'");
    values[name] = value;
  }
  StereoRig rig;
  // A value its field cannot hold is an error, not a cast: whole pixels for the size.
  auto take = [&](const char* name, auto& field) {
    using Field = std::remove_reference_t<decltype(field)>;
    const auto it = values.find(name);
    if (it == values.end()) throw Error(where + ": missing '" + name + "'");
    const double v = it->second;
    const bool whole = v == std::floor(v) && std::abs(v) <= 1e9;
    if (std::is_integral_v<Field> ? !whole : !(std::abs(v) <= std::numeric_limits<float>::max()))
      throw Error(where + ": '" + name + "' = " + number_text(v) + " is " +
                  (std::is_integral_v<Field> ? "not a whole number of pixels" : "out of range"));
    field = static_cast<Field>(v);
    values.erase(it);
  };
  take("width", rig.width);
  take("height", rig.height);
  take("fx", rig.fx);
  take("fy", rig.fy);
  take("cx", rig.cx);
  take("cy", rig.cy);
  take("baseline_mm", rig.baseline_mm);
  if (!values.empty()) throw Error(where + ": unknown key '" + values.begin()->first + "'");
  try {
    rig.validate();
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  return rig;
}

}  // namespace sh
