// SPDX-License-Identifier: GPL-3.0-or-later
#include "synth/scene_layout.h"
#include "synth/procedural_noise.h"

#include <cmath>
#include <functional>

namespace sml {
namespace synth {
namespace internal {

namespace {

// Objects start below the lowest ground point, so that they touch the bumpy ground everywhere.
constexpr double underground = -0.5;

// Sequential draws from a counter: the layout is built on one thread, and a
// draw depends only on the seed and its rank.
class Draws
{
public:
  explicit Draws(std::uint64_t key) : m_key(key) {}
  double operator()(double lo, double hi) { return uniform(m_key, m_next++, lo, hi); }

private:
  std::uint64_t m_key;
  std::uint64_t m_next = 0;
};

using Height_field = std::function<double(double, double)>;

Height_field make_ground_height(std::uint64_t key, double amplitude)
{
  return [key, amplitude](double x, double y) {
    const Eigen::Vector3d p(x, y, 0.0);
    return amplitude * (0.75 * smooth_field_3d(hash_key(key, 0), p, 1.0 / 7.0) +
                        0.25 * smooth_field_3d(hash_key(key, 1), p, 1.0 / 1.8));
  };
}

void add_ground(Scene_layout& layout, const Height_field& h, double x0, double x1, double y0, double y1)
{
  Patch p;
  p.at = [=](double u, double v) {
    const double x = x0 + u * (x1 - x0), y = y0 + v * (y1 - y0);
    return Eigen::Vector3d(x, y, h(x, y));
  };
  p.length_u = x1 - x0;
  p.length_v = y1 - y0;
  p.label = ground;
  layout.patches.push_back(p);
}

void add_tree(Scene_layout& layout, Draws& draw, std::uint64_t key, const Height_field& h, double x, double y)
{
  const double g = h(x, y);
  const double trunk_height = draw(2.2, 3.0), crown = draw(1.4, 2.0);
  layout.patches.push_back(make_cylinder({x, y}, draw(0.14, 0.22), underground, g + trunk_height + 0.3 * crown,
                                         vegetation));
  const Eigen::Vector3d radii(crown, crown * draw(0.85, 1.15), crown * draw(0.75, 0.95));
  layout.patches.push_back(
      make_blob(Eigen::Vector3d(x, y, g + trunk_height + 0.7 * radii.z()), radii, 0.16, key, vegetation));
  layout.shades.push_back({Eigen::Vector2d(x, y), 1.1 * crown});
}

void add_car(Scene_layout& layout, Draws& draw, const Height_field& h, double x, double y, double yaw)
{
  const double g = h(x, y);
  const double half_length = draw(1.9, 2.3), half_width = draw(0.85, 0.95);
  const double body_top = g + draw(0.9, 1.05), roof = body_top + draw(0.45, 0.6);
  add_box(layout.patches, {x, y}, yaw, half_length, half_width, g - 0.3, body_top, other, other);
  const Eigen::Vector2d cabin = Eigen::Vector2d(x, y) - 0.15 * half_length * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  add_box(layout.patches, cabin, yaw, 0.55 * half_length, 0.9 * half_width, body_top - 0.05, roof, other, other);
}

Camera_spot look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target, bool drone)
{
  return Camera_spot{position, target, drone};
}

// A quarter of the views (the third of every four) fly at drone height, the rest at eye height.
bool is_drone(int i) { return i % 4 == 2; }

Scene_layout make_street(const Synth_options& options, std::uint64_t key)
{
  Scene_layout layout;
  Draws draw(hash_key(key, 1));
  const Height_field h = make_ground_height(hash_key(key, 2), 0.12);
  // The ground reaches just under the buildings: a reconstructed mesh has
  // little of what no camera sees.
  add_ground(layout, h, -33.0, 26.0, -9.5, 9.5);

  // Two rows of buildings along the street (facades facing +-y, side walls
  // +-x in the gaps) and one across its end (facing -x).
  for (int side : {1, -1}) {
    double x = -31.0 + draw(0.0, 2.0);
    while (x < 21.0) {
      const double w = draw(7.0, 13.0), depth = draw(3.0, 5.0), height = draw(6.0, 13.0);
      add_box(layout.patches, {x + w / 2, side * (8.0 + depth / 2)}, 0.0, w / 2, depth / 2, underground, height, wall,
              other);
      x += w + draw(1.5, 3.5);
    }
  }
  add_box(layout.patches, {26.5, 0.0}, 0.0, 1.5, 8.0, underground, draw(8.0, 14.0), wall, other);

  // Parked cars on both sides, one in the lane.
  for (int side : {1, -1})
    for (int k = 0; k < 3; ++k) {
      const double x = -18.0 + 13.0 * k + draw(-3.0, 3.0);
      add_car(layout, draw, h, x, side * draw(4.4, 4.8), (side > 0 ? 0.0 : pi) + draw(-0.08, 0.08));
    }
  add_car(layout, draw, h, draw(-6.0, 6.0), -1.6, draw(-0.05, 0.05));

  // Trees on the sidewalks.
  for (int side : {1, -1})
    for (int k = 0; k < 4; ++k)
      add_tree(layout, draw, hash_key(key, 100 + 10 * (side + 1) + k), h, -24.0 + 14.0 * k + draw(-2.5, 2.5),
               side * draw(6.0, 6.6));

  // A road sign: a thin pole and a plate facing the street.
  const double sx = draw(-10.0, 10.0), sy = -draw(5.6, 6.0);
  layout.patches.push_back(make_cylinder({sx, sy}, 0.05, underground, h(sx, sy) + 2.6, other));
  add_box(layout.patches, {sx, sy + 0.08}, draw(-0.2, 0.2), 0.35, 0.03, h(sx, sy) + 1.9, h(sx, sy) + 2.6, other,
          other);

  // Cameras walk (and fly) down the street, looking at the facades, one along
  // the street at the building across its end.
  const int n = options.views;
  for (int i = 0; i < n; ++i) {
    const double x = -22.0 + 42.0 * (i + 0.5) / n + draw(-1.0, 1.0);
    const double y = draw(-2.5, 2.5);
    const double side = (i % 2 == 0) ? 1.0 : -1.0;
    if (i == n - 1 && n > 1) {
      layout.cameras.push_back(look_at({x - 8.0, y, draw(1.5, 1.9)}, {28.0, draw(-3.0, 3.0), 4.0}, false));
    } else if (is_drone(i)) {
      layout.cameras.push_back(look_at({x, y - side * 3.0, draw(7.0, 11.0)},
                                       {x + draw(-4.0, 4.0), side * draw(4.0, 8.0), draw(0.0, 2.0)}, true));
    } else {
      // Diagonally down the street: ground, cars, trees and facades in one view.
      const double along = (i % 3 == 0 ? -1.0 : 1.0) * draw(7.0, 16.0);
      layout.cameras.push_back(look_at({x, y, draw(1.5, 1.9)},
                                       {x + along, side * draw(5.0, 8.0), draw(0.5, 2.5)}, false));
    }
  }
  return layout;
}

Scene_layout make_fountain(const Synth_options& options, std::uint64_t key)
{
  Scene_layout layout;
  Draws draw(hash_key(key, 1));
  const Height_field h = make_ground_height(hash_key(key, 2), 0.06);
  add_ground(layout, h, -17.0, 17.0, -16.0, 10.0);

  // The wall behind (facing -y) and a building at the side (facing -x).
  add_box(layout.patches, {0.0, 7.0}, 0.0, 14.0, 0.6, underground, draw(8.0, 10.0), wall, other);
  add_box(layout.patches, {14.0, -1.0}, 0.0, 2.0, 5.0, underground, draw(6.0, 9.0), wall, other);

  // The fountain: a basin with a rim and a ring of small columns, a fluted
  // pedestal, two tiers and a finial. Everything is class "other".
  const Eigen::Vector2d c(0.0, 0.0);
  const double R = draw(3.0, 3.4), rim = R - 0.3, top = 0.7, water = 0.45;
  layout.patches.push_back(make_cylinder(c, R, underground, top, other, false, 24, 0.015));
  layout.patches.push_back(make_disc(c, R, rim, top, true, other));
  layout.patches.push_back(make_cylinder(c, rim, water - 0.05, top, other, true));
  layout.patches.push_back(make_disc(c, rim, 0.0, water, true, other));
  const int columns = 8;
  for (int k = 0; k < columns; ++k) {
    const double a = 2.0 * pi * (k + 0.5) / columns;
    const Eigen::Vector2d q = c + (R - 0.15) * Eigen::Vector2d(std::cos(a), std::sin(a));
    layout.patches.push_back(make_cylinder(q, 0.12, top - 0.05, top + 1.1, other, false, 8, 0.08));
    layout.patches.push_back(make_blob({q.x(), q.y(), top + 1.2}, {0.16, 0.16, 0.16}, 0.0, 0, other));
  }
  const double t1 = draw(2.0, 2.4), t2 = t1 + draw(1.0, 1.3);
  layout.patches.push_back(make_cylinder(c, 0.5, water - 0.1, t1, other, false, 16, 0.06));
  layout.patches.push_back(make_disc(c, 1.6, 0.0, t1, false, other));
  layout.patches.push_back(make_cylinder(c, 1.6, t1, t1 + 0.3, other, false, 32, 0.02));
  layout.patches.push_back(make_disc(c, 1.6, 0.0, t1 + 0.3, true, other));
  layout.patches.push_back(make_cylinder(c, 0.3, t1 + 0.25, t2, other, false, 12, 0.08));
  layout.patches.push_back(make_disc(c, 0.9, 0.0, t2, false, other));
  layout.patches.push_back(make_cylinder(c, 0.9, t2, t2 + 0.2, other, false, 24, 0.03));
  layout.patches.push_back(make_disc(c, 0.9, 0.0, t2 + 0.2, true, other));
  layout.patches.push_back(make_blob({c.x(), c.y(), t2 + 0.5}, {0.32, 0.32, 0.4}, 0.05, hash_key(key, 3), other));

  for (int side : {1, -1}) add_tree(layout, draw, hash_key(key, 10 + side), h, side * draw(7.0, 8.5), draw(1.5, 3.5));

  // Cameras on an arc in front of the fountain, looking at it, some at the wall.
  const int n = options.views;
  for (int i = 0; i < n; ++i) {
    const double a = -pi + pi * (i + 0.5) / n + draw(-0.1, 0.1);
    const double r = draw(7.0, 12.0);
    const Eigen::Vector3d p(r * std::cos(a), r * std::sin(a), is_drone(i) ? draw(5.0, 8.0) : draw(1.5, 1.9));
    const Eigen::Vector3d t = (i % 3 == 1) ? Eigen::Vector3d(draw(-6.0, 6.0), 6.0, draw(2.0, 5.0))
                                           : Eigen::Vector3d(draw(-1.0, 1.0), draw(-0.5, 1.0), draw(0.8, 2.2));
    layout.cameras.push_back(look_at(p, t, is_drone(i)));
  }
  return layout;
}

Scene_layout make_courtyard(const Synth_options& options, std::uint64_t key)
{
  Scene_layout layout;
  Draws draw(hash_key(key, 1));
  const Height_field h = make_ground_height(hash_key(key, 2), 0.08);
  const double S = 12.0;
  add_ground(layout, h, -S - 1.5, S + 1.5, -S - 1.5, S + 1.5);

  // Four walls; their inner sides face the centre.
  add_box(layout.patches, {0.0, S + 0.5}, 0.0, S + 1.0, 0.5, underground, draw(7.0, 10.0), wall, other);
  add_box(layout.patches, {0.0, -S - 0.5}, 0.0, S + 1.0, 0.5, underground, draw(7.0, 10.0), wall, other);
  add_box(layout.patches, {S + 0.5, 0.0}, 0.0, 0.5, S, underground, draw(7.0, 10.0), wall, other);
  add_box(layout.patches, {-S - 0.5, 0.0}, 0.0, 0.5, S, underground, draw(7.0, 10.0), wall, other);

  // Trees in the corners and a hedge along the west wall.
  for (int sx : {1, -1})
    for (int sy : {1, -1})
      add_tree(layout, draw, hash_key(key, 20 + 2 * (sx + 1) + (sy + 1)), h, sx * (S - draw(3.0, 4.0)),
               sy * (S - draw(3.0, 4.0)));
  const double hy = draw(-4.0, 4.0);
  layout.patches.push_back(
      make_blob({-S + 1.2, hy, 0.45}, {0.7, draw(2.5, 3.5), 0.75}, 0.12, hash_key(key, 30), vegetation));
  layout.shades.push_back({Eigen::Vector2d(-S + 1.2, hy), 1.0});

  // Benches (other) in front of the north and south walls, a planter by the east wall.
  for (int side : {1, -1}) {
    const double bx = draw(-5.0, 5.0), by = side * (S - 2.0);
    add_box(layout.patches, {bx, by}, 0.0, 1.0, 0.3, underground, h(bx, by) + 0.48, other, other);
  }
  const double py = draw(-5.0, 5.0);
  layout.patches.push_back(make_cylinder({S - 1.8, py}, 0.6, underground, h(S - 1.8, py) + 0.8, other));
  layout.patches.push_back(make_disc({S - 1.8, py}, 0.6, 0.0, h(S - 1.8, py) + 0.8, true, other));

  // Cameras inside, looking out at the walls all around.
  const int n = options.views;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * pi * (i + 0.5) / n + draw(-0.2, 0.2);
    const double r = draw(2.5, 5.0);
    const Eigen::Vector3d p(r * std::cos(a), r * std::sin(a), is_drone(i) ? draw(4.0, 6.0) : draw(1.5, 1.9));
    const double b = a + draw(-0.4, 0.4);
    const Eigen::Vector3d t(p.x() + 10.0 * std::cos(b), p.y() + 10.0 * std::sin(b), draw(0.0, 3.0));
    layout.cameras.push_back(look_at(p, t, is_drone(i)));
  }
  return layout;
}

} // namespace

Scene_layout make_scene_layout(const Synth_options& options)
{
  const std::uint64_t key = hash_key(options.seed, 0x1A7047ull);
  switch (options.preset) {
  case Preset::street:
  case Preset::failure: return make_street(options, key);
  case Preset::fountain: return make_fountain(options, key);
  case Preset::courtyard: return make_courtyard(options, key);
  }
  return make_street(options, key);
}

} // namespace internal
} // namespace synth
} // namespace sml
