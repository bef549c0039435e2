// A task written as data (spec_task.h) on the MuJoCo engine: its scene generated as MJCF.
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "sim/bullet/spec_task.h"
#include "sim/world.h"

namespace fdb::sim::bullet {

namespace {

void Vec(std::ostream& x, const Eigen::Vector3d& v) { x << v.x() << " " << v.y() << " " << v.z(); }
void Rgba(std::ostream& x, const std::array<float, 4>& c) { x << c[0] << " " << c[1] << " " << c[2] << " " << c[3]; }

}  // namespace

std::string SpecMjcf(const XArmTaskSpec& spec) {
  std::ostringstream x;
  x.precision(9);
  x << "<mujoco model=\"" << spec.suite << "_" << spec.name << "\">\n"
    << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
    << "  <include file=\"" << AssetPath("rooms/xarm_tabletop.xml") << "\"/>\n"
    << "  <include file=\"" << AssetPath("rooms/object_defaults.xml") << "\"/>\n"
    << "  <include file=\"" << AssetPath("robots/panda.xml") << "\"/>\n"
    << "  <worldbody>\n";
  for (const SiteSpec& site : spec.sites) {
    bool found = false;
    for (const BodySpec& b : spec.bodies) found = found || b.name == site.body;
    if (!found) throw Error("task " + spec.name + ": site '" + site.name + "' is on '" + site.body + "', not a body of the spec");
  }
  for (const BodySpec& b : spec.bodies) {
    std::vector<BoxPart> parts = b.parts;
    if (parts.empty()) parts.push_back({Eigen::Vector3d::Zero(), b.half_extents, {0, 0, 0, 0}});
    double volume = 0;
    for (const BoxPart& p : parts) volume += p.half_extents.prod();
    if (!(b.mass > 0) || !(volume > 0)) throw Error("task " + spec.name + ": body '" + b.name + "' needs a positive mass and size");
    x << "    <body name=\"" << b.name << "\" pos=\"";
    Vec(x, b.pos);
    x << "\" euler=\"0 0 " << b.yaw << "\">\n      <freejoint name=\"" << b.name << "_joint\"/>\n";
    for (size_t k = 0; k < parts.size(); ++k) {
      const BoxPart& p = parts[k];
      x << "      <geom name=\"" << b.name << "_part" << k << "\" class=\"object\" type=\"box\" pos=\"";
      Vec(x, p.center);
      x << "\" size=\"";
      Vec(x, p.half_extents);
      x << "\" mass=\"" << b.mass * p.half_extents.prod() / volume << "\" friction=\"" << b.friction
        << " 0.3 0.1\" rgba=\"";
      Rgba(x, p.rgba[3] > 0 ? p.rgba : b.rgba);
      x << "\"/>\n";
    }
    for (const SiteSpec& s : spec.sites) {
      if (s.body != b.name) continue;
      x << "      <site name=\"" << s.name << "\" type=\"box\" pos=\"";
      Vec(x, s.offset);
      x << "\" size=\"";
      Vec(x, s.half_extents);
      x << "\" rgba=\"0 0 0 0\" group=\"5\"/>\n";
    }
    x << "    </body>\n";
  }
  x << "  </worldbody>\n</mujoco>\n";
  return x.str();
}

MjSpecTask::MjSpecTask(XArmTaskSpec spec) : SpecTaskOf(std::move(spec)), xml_(SpecMjcf(s_)) {}

}  // namespace fdb::sim::bullet
