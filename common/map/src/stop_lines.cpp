// Geometric stop lines and clearing points at crossroads (see stop_lines.hpp).
#include "coopnav/map/stop_lines.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "coopnav/core/angles.hpp"
#include "coopnav/map/driven_line.hpp"

namespace coopnav::map
{
namespace
{

using core::Vec2;
// A convex counter-clockwise polygon: a rectangle, or the Minkowski sum of two (<= 8
// vertices). Fixed storage: the exact test runs tens of thousands of times per city.
struct Polygon
{
  std::array<Vec2, 8> v;
  std::size_t n{0};

  std::size_t size() const { return n; }
  const Vec2 & operator[](std::size_t i) const { return v[i]; }
  void push_back(const Vec2 & p) { v[n++] = p; }
};

// Lane pieces within this angle of the standing car's heading (or its reverse) are lanes
// alongside: only overlap counts there (see the header).
const double kParallelSin = std::sin(core::deg_to_rad(10.0));
// Stop lines and clearing points land this far beyond the last blocked position, so that the
// car there is strictly clear of the margin, not touching it.
constexpr double kEpsM = 0.01;
// Rounds of the per-crossroad fixed point before a crossroad still creeping outwards is
// treated as overlapping lanes; in practice one or two rounds change anything.
constexpr int kMaxRounds = 12;
// Rounds over the crossroads of clusters (compute_crossroad_limits); Krems settles in 3.
constexpr int kMaxClusterRounds = 6;
constexpr double kSamePointM = 1e-9;
// A driven line this much farther from its polygon than the simplification's tolerance has
// left the lane [m].
constexpr double kOffLaneM = 0.05;
// Kinds of path pieces. A connector keeps the clearance plus the turn's off-tracking allowance
// from a standing car, whatever the lanes' directions. A turn's arc off its lane (before the
// entry or after the exit) keeps the clearance unless it runs alongside the standing car's
// lane (within 10 degrees, judged by the lanes' directions: only overlap counts there, as for
// the lanes themselves); capped lanes are still solved against both (they promise to clear
// the turns).
constexpr char kLane = 0;
constexpr char kConnector = 1;
constexpr char kTurnOffLane = 2;
// A turn's arc off its lane alongside the standing car keeps this much from it: cars track
// their corridors to a few centimetres, and a corridor rounded over two close crossroads
// passed 1-2 cm from a car standing at its stop line alongside (Krems 149/139, N = 100 seed 4:
// tracking 1.3 cm off it, the car crossing grazed it).
constexpr double kAlongsideOffLaneM = 0.10;

double cross(const Vec2 & a, const Vec2 & b) { return a.x() * b.y() - a.y() * b.x(); }

// Minkowski sum of two convex counter-clockwise polygons, by merging their edges by angle.
Polygon minkowski_sum(const Polygon & a, const Polygon & b)
{
  auto lowest = [](const Polygon & poly) {
    std::size_t k = 0;
    for (std::size_t i = 1; i < poly.size(); ++i) {
      if (poly[i].y() < poly[k].y() || (poly[i].y() == poly[k].y() && poly[i].x() < poly[k].x())) {
        k = i;
      }
    }
    return k;
  };
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  const std::size_t i0 = lowest(a);
  const std::size_t j0 = lowest(b);
  Polygon out;
  std::size_t i = 0;
  std::size_t j = 0;
  while ((i < n || j < m) && out.size() < out.v.size()) {
    out.push_back(a[(i0 + i) % n] + b[(j0 + j) % m]);
    if (i == n) {
      ++j;
      continue;
    }
    if (j == m) {
      ++i;
      continue;
    }
    const double c = cross(a[(i0 + i + 1) % n] - a[(i0 + i) % n],
                           b[(j0 + j + 1) % m] - b[(j0 + j) % m]);
    if (c >= 0.0) {
      ++i;
    }
    if (c <= 0.0) {
      ++j;
    }
  }
  return out;
}

// Rectangle centred at c along the unit direction t, half sizes along and across.
Polygon rectangle(const Vec2 & c, const Vec2 & t, double half_len, double half_wid)
{
  const Vec2 n(-t.y(), t.x());
  Polygon r;
  r.push_back(c - half_len * t - half_wid * n);
  r.push_back(c + half_len * t - half_wid * n);
  r.push_back(c + half_len * t + half_wid * n);
  r.push_back(c - half_len * t + half_wid * n);
  return r;
}

// Parameter interval [t0, t1] of p0 + t (p1 - p0), t in [0, 1], inside the convex polygon
// (boundary included); false if the segment misses it (Cyrus-Beck).
bool clip_segment(const Polygon & poly, const Vec2 & p0, const Vec2 & p1, double & t0, double & t1)
{
  t0 = 0.0;
  t1 = 1.0;
  const Vec2 d = p1 - p0;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 & a = poly[i];
    const Vec2 e = poly[(i + 1) % n] - a;
    // Inside: cross(e, p - a) >= 0 for a counter-clockwise polygon.
    const double f0 = cross(e, p0 - a);
    const double df = cross(e, d);
    if (std::abs(df) < 1e-15) {
      if (f0 < 0.0) {
        return false;
      }
      continue;
    }
    const double t = -f0 / df;
    if (df > 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) {
      return false;
    }
  }
  return true;
}

// Parameter interval of p0 + t (p1 - p0), t in [0, 1], within distance m of the convex polygon
// (the polygon grown by a disc: itself, one strip per edge, one disc per vertex; the union is
// convex, so the hull of the pieces' intervals is the answer).
bool clip_segment_grown(const Polygon & poly, double m, const Vec2 & p0, const Vec2 & p1,
                        double & lo, double & hi)
{
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  auto take = [&](double a, double b) {
    lo = std::min(lo, a);
    hi = std::max(hi, b);
  };
  double a = 0.0;
  double b = 0.0;
  if (clip_segment(poly, p0, p1, a, b)) {
    take(a, b);
  }
  if (m <= 0.0) {
    return lo <= hi;
  }
  const Vec2 d = p1 - p0;
  const double dd = d.squaredNorm();
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 & q = poly[i];
    const Vec2 e = poly[(i + 1) % n] - q;
    const double len = e.norm();
    if (len > 1e-12) {
      // Outward strip of the edge (the polygon is counter-clockwise: outward is -left).
      const Vec2 out = Vec2(e.y(), -e.x()) / len * m;
      Polygon strip;  // counter-clockwise
      strip.push_back(q);
      strip.push_back(q + out);
      strip.push_back(q + e + out);
      strip.push_back(q + e);
      if (clip_segment(strip, p0, p1, a, b)) {
        take(a, b);
      }
    }
    // Disc of radius m at the vertex: |p0 + t d - q|^2 <= m^2.
    const Vec2 w = p0 - q;
    if (dd < 1e-18) {
      if (w.squaredNorm() <= m * m) {
        take(0.0, 1.0);
      }
      continue;
    }
    const double bq = w.dot(d) / dd;
    const double disc = bq * bq - (w.squaredNorm() - m * m) / dd;
    if (disc >= 0.0) {
      const double r = std::sqrt(disc);
      const double t0 = std::max(0.0, -bq - r);
      const double t1 = std::min(1.0, -bq + r);
      if (t0 <= t1) {
        take(t0, t1);
      }
    }
  }
  return lo <= hi;
}

// A polyline with arc lengths, pieces i -> i+1.
struct Path
{
  std::vector<Vec2> pts;
  std::vector<double> s;
  // Per piece: kLane, kConnector (over the pass), or kTurnOffLane (a driven line's arc off its
  // lane before or after the pass).
  std::vector<char> connector;
  // Per piece, the direction of the lane it runs on, for telling lanes alongside apart from
  // crossing ones; empty: the piece's own (a polygon's pieces are its lanes').
  std::vector<Vec2> lane_dirs;

  void add(const Vec2 & p, char kind)
  {
    if (!pts.empty()) {
      const double d = (p - pts.back()).norm();
      if (d <= kSamePointM) {
        return;
      }
      s.push_back(s.back() + d);
      connector.push_back(kind);
    } else {
      s.push_back(0.0);
    }
    pts.push_back(p);
  }
  double heading(std::size_t piece) const
  {
    const Vec2 d = dir(piece);
    return std::atan2(d.y(), d.x());
  }
  Vec2 dir(std::size_t piece) const { return (pts[piece + 1] - pts[piece]).normalized(); }
  Vec2 lane_dir(std::size_t piece) const
  {
    return lane_dirs.empty() ? dir(piece) : lane_dirs[piece];
  }
  Vec2 at(std::size_t piece, double s_m) const
  {
    const double t = (s_m - s[piece]) / (s[piece + 1] - s[piece]);
    return pts[piece] + t * (pts[piece + 1] - pts[piece]);
  }
  std::size_t pieces() const { return pts.empty() ? 0 : pts.size() - 1; }
};

// The polyline of a lane, extended straight by `ext_m` before its start and after its end
// (stands in for the neighbouring crossroads when a lane is shorter than a car).
Path lane_path(const GeometricGraph & gg, const TgEdge & e, double ext_m)
{
  std::vector<Vec2> p;
  for (const std::uint32_t n : e.gg_nodes) {
    if (p.empty() || (gg.node(n).position - p.back()).norm() > kSamePointM) {
      p.push_back(gg.node(n).position);
    }
  }
  Path path;
  if (p.size() < 2) {
    return path;
  }
  path.add(p.front() - ext_m * (p[1] - p[0]).normalized(), kLane);
  for (const auto & q : p) {
    path.add(q, kLane);
  }
  path.add(p.back() + ext_m * (p.back() - p[p.size() - 2]).normalized(), kLane);
  return path;
}

// The length of a lane_path between its two extensions: the lane itself.
double lane_span_m(const Path & l)
{
  return l.pieces() < 2 ? 0.0 : l.s[l.s.size() - 2] - l.s[1];
}

// One (in-lane, out-lane) path through a crossroad: the itinerary's polygon, or the line a car
// drives along it (driven_line), whose arc length differs from the polygon's where it cuts a
// corner. Stop lines and clearing points are in the polygon's measure (the car measures them
// on its itinerary): sigma maps each point of the path to it.
struct Through
{
  std::uint32_t in;
  std::uint32_t out;
  Path path;
  double entry_s{0.0};  // in-lane end, on path
  double exit_s{0.0};   // out-lane start, on path
  double allowance_m{0.0};
  std::vector<double> sigma;  // per point of path: polygon arc length (non-decreasing)
  bool driven{false};         // the driven line, not the polygon
  double poly_entry_s{0.0};
  double poly_exit_s{0.0};
  // A path through two crossroads joined by a short lane (StopLineParams::cluster_lane_m): that
  // lane, entry_s..exit_s spanning both; kInvalidId for a path through one crossroad.
  std::uint32_t via{kInvalidId};

  // Polygon arc length at arc length r of path, and back.
  double sigma_at(double r) const { return interpolate(path.s, sigma, r); }
  double r_at(double poly_s) const { return interpolate(sigma, path.s, poly_s); }

  static double interpolate(const std::vector<double> & xs, const std::vector<double> & ys,
                            double x)
  {
    if (x <= xs.front()) {
      return ys.front() + (x - xs.front());
    }
    if (x >= xs.back()) {
      return ys.back() + (x - xs.back());
    }
    const std::size_t i =
      static_cast<std::size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin());
    const double span = xs[i] - xs[i - 1];
    const double t = span > 1e-12 ? (x - xs[i - 1]) / span : 0.0;
    return ys[i - 1] + t * (ys[i] - ys[i - 1]);
  }
};

// The polygon path in -> out: the in-lane (with its extension before the start), the
// connector, the out-lane (with its extension after the end). Through a cluster, the short lane
// `via` (without its extensions) lies between two connectors, where via_span gets it.
Through polygon_through(std::uint32_t in, std::uint32_t out, const Path & li, const Path & lo,
                        const Path * via = nullptr, PassSpan * via_span = nullptr)
{
  Through t{in, out, {}, 0.0, 0.0, 0.0, {}, false, 0.0, 0.0};
  for (std::size_t k = 0; k + 1 < li.pts.size(); ++k) {
    t.path.add(li.pts[k], kLane);
  }
  t.entry_s = t.path.s.back();
  if (via != nullptr) {
    for (std::size_t k = 1; k + 1 < via->pts.size(); ++k) {
      t.path.add(via->pts[k], kConnector);
      if (k == 1 && via_span != nullptr) {
        via_span->entry_s_m = t.path.s.back();
      }
    }
    if (via_span != nullptr) {
      via_span->exit_s_m = t.path.s.back();
    }
  }
  t.path.add(lo.pts[1], kConnector);
  t.exit_s = t.path.s.back();
  for (std::size_t k = 2; k < lo.pts.size(); ++k) {
    t.path.add(lo.pts[k], kLane);
  }
  t.sigma = t.path.s;
  t.poly_entry_s = t.entry_s;
  t.poly_exit_s = t.exit_s;
  return t;
}

// The line a car drives along polygon path t (driven_line): straight runs merged into one
// piece each (the sweep test is per piece), each piece of its kind. `neighbours` are
// the crossroads at the far ends of its lanes, as passes of no length: a trip passes them
// too, which moves the line's anchors and corner bounds near them.
Through driven_through(const Through & t, const std::vector<PassSpan> & neighbours,
                       const StopLineParams & p)
{
  // Only the stretch a stop line or clearing point can reach: beyond it the line is pinned to
  // the lane (its anchors, 2 aprons from the pass) and nothing here depends on it.
  const RoundingOptions rounding = driven_rounding(p);
  const double reach = p.max_setback_m + p.car_length_m + 2.0 * rounding.crossroad_apron_m + 5.0;
  Path poly;
  for (std::size_t k = 0; k < t.path.pieces(); ++k) {
    const double lo = std::max(t.path.s[k], t.entry_s - reach);
    const double hi = std::min(t.path.s[k + 1], t.exit_s + reach);
    if (lo <= hi) {
      poly.add(t.path.at(k, lo), kLane);
      poly.add(t.path.at(k, hi), kLane);
    }
  }
  const double base = std::max(t.path.s.front(), t.entry_s - reach);
  for (double & x : poly.s) {
    x += base;  // back into t.path's measure
  }
  std::vector<PassSpan> passes = neighbours;
  passes.push_back({t.entry_s, t.exit_s});
  const std::vector<Vec2> line = driven_line(poly.pts, poly.s, passes, rounding);
  // Polygon arc length of each point, never going back, and how far off the polygon it is.
  std::vector<double> sigma;
  std::vector<double> off;
  for (const PolygonProjection & q : project_forward(line, poly.pts, poly.s, poly.s.front())) {
    sigma.push_back(sigma.empty() ? q.s_m : std::max(q.s_m, sigma.back()));
    off.push_back(q.off_m);
  }
  // A piece over the pass is a connector; one off the lanes before the entry or after the exit
  // (a turn's arc cutting the corner) a turn off the lane.
  auto turning = [&](std::size_t i0, std::size_t i1) -> char {
    const double mid = 0.5 * (sigma[i0] + sigma[i1]);
    if (mid >= t.entry_s && mid <= t.exit_s) {
      return kConnector;
    }
    return std::max(off[i0], off[i1]) > rounding.simplify_tolerance_m + kOffLaneM ? kTurnOffLane
                                                                                 : kLane;
  };
  // Keep the corners of the line only: a point between two collinear pieces goes.
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (!keep.empty() && (line[i] - line[keep.back()]).norm() <= kSamePointM) {
      continue;
    }
    if (keep.size() >= 2 && i + 1 < line.size()) {
      const Vec2 a = line[keep.back()] - line[keep[keep.size() - 2]];
      const Vec2 b = line[i] - line[keep.back()];
      const bool same_kind =
        turning(keep[keep.size() - 2], keep.back()) == turning(keep.back(), i);
      if (same_kind && std::abs(cross(a, b)) <= 1e-9 * a.norm() * b.norm() && a.dot(b) > 0.0) {
        keep.back() = i;  // the previous point lay on the straight from its predecessor to here
        continue;
      }
    }
    keep.push_back(i);
  }
  Through d{t.in, t.out, {}, 0.0, 0.0, t.allowance_m, {}, true, t.entry_s, t.exit_s};
  // The polygon's piece at polygon arc length x.
  auto polygon_dir = [&poly](double x) {
    std::size_t k = static_cast<std::size_t>(
      std::upper_bound(poly.s.begin(), poly.s.end(), x) - poly.s.begin());
    k = std::clamp<std::size_t>(k, 1, poly.pieces()) - 1;
    return poly.dir(k);
  };
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const std::size_t i = keep[k];
    const double mid = k == 0 ? sigma[i] : 0.5 * (sigma[keep[k - 1]] + sigma[i]);
    d.path.add(line[i], k > 0 ? turning(keep[k - 1], i) : kLane);
    if (k > 0) {
      d.path.lane_dirs.push_back(polygon_dir(mid));
    }
    d.sigma.push_back(sigma[i]);
  }
  d.entry_s = d.r_at(t.entry_s);
  d.exit_s = d.r_at(t.exit_s);
  d.via = t.via;
  return d;
}

// Swept area of the body along one piece of a path, inside the window.
struct Sweep
{
  Polygon hull;
  Vec2 centre;
  double radius{0.0};
  Vec2 dir;  // of the lane it runs on (Path::lane_dir), unit
  char kind{kLane};
  double allowance_m{0.0};
  std::uint32_t in;
  std::uint32_t out;
  std::uint32_t via{kInvalidId};  // Through::via
};

std::vector<Sweep> sweeps_of(const Through & t, double w0, double w1, const StopLineParams & p)
{
  std::vector<Sweep> out;
  if (!(w0 < w1)) {
    return out;
  }
  const double hl = 0.5 * p.car_length_m;
  const double hw = 0.5 * p.car_width_m;
  const Path & path = t.path;
  for (std::size_t k = 0; k < path.pieces(); ++k) {
    const double a = std::max(w0, path.s[k]);
    const double b = std::min(w1, path.s[k + 1]);
    if (a > b) {
      continue;
    }
    // The body slides along its own axis: the swept area is the body lengthened by the slide.
    const Vec2 h = path.dir(k);
    Sweep sw;
    sw.hull = rectangle(0.5 * (path.at(k, a) + path.at(k, b)), h, hl + 0.5 * (b - a), hw);
    sw.centre = 0.5 * (path.at(k, a) + path.at(k, b));
    sw.radius = 0.5 * (b - a) + std::hypot(hl, hw);
    sw.dir = path.lane_dir(k);
    sw.kind = path.connector[k];
    sw.allowance_m = sw.kind == kConnector ? t.allowance_m : 0.0;
    sw.in = t.in;
    sw.out = t.out;
    sw.via = t.via;
    out.push_back(std::move(sw));
  }
  return out;
}

// Largest d in [0, cap] at which the body centred at `origin_s + sign * (d + L/2)` on `body`
// comes within the margin of one of `obstacles`; -1 if none does.
double farthest_blocked(const Path & body, double origin_s, double sign, double cap,
                        const std::vector<const Sweep *> & obstacles, const StopLineParams & p)
{
  const double hl = 0.5 * p.car_length_m;
  const double hw = 0.5 * p.car_width_m;
  const double body_radius = std::hypot(hl, hw);
  // Centre range of the body [c_lo, c_hi] as d runs over [0, cap].
  const double c_a = origin_s + sign * hl;
  const double c_b = origin_s + sign * (cap + hl);
  const double c_lo = std::min(c_a, c_b);
  const double c_hi = std::max(c_a, c_b);
  struct Candidate
  {
    double d_bound;
    double margin;
    const Sweep * sweep;
  };
  // The sweeps within reach of the box around the centres' range, at the widest margin. The
  // exact bound below runs per piece and sweep; most of a crossroad's sweeps are far from a
  // given lane, and this test (one per sweep) drops them before it (72 % of a Krems load was
  // the per-piece bound over every sweep).
  Vec2 box_lo = Vec2::Constant(std::numeric_limits<double>::infinity());
  Vec2 box_hi = -box_lo;
  for (std::size_t k = 0; k < body.pieces(); ++k) {
    const double a = std::max(c_lo, body.s[k]);
    const double b = std::min(c_hi, body.s[k + 1]);
    if (a <= b) {
      for (const Vec2 & q : {body.at(k, a), body.at(k, b)}) {
        box_lo = box_lo.cwiseMin(q);
        box_hi = box_hi.cwiseMax(q);
      }
    }
  }
  if (!(box_lo.x() <= box_hi.x())) {
    return -1.0;
  }
  std::vector<const Sweep *> near;
  for (const Sweep * sw : obstacles) {
    const double reach = body_radius + sw->radius + p.clearance_m + sw->allowance_m;
    const Vec2 gap = (box_lo - sw->centre).cwiseMax(sw->centre - box_hi).cwiseMax(0.0);
    if (gap.squaredNorm() <= reach * reach) {
      near.push_back(sw);
    }
  }
  std::vector<Candidate> candidates;
  double worst = -1.0;
  for (std::size_t k = 0; k < body.pieces(); ++k) {
    const double a = std::max(c_lo, body.s[k]);
    const double b = std::min(c_hi, body.s[k + 1]);
    if (a > b) {
      continue;
    }
    const Vec2 t = body.dir(k);
    const Vec2 lane_t = body.lane_dir(k);
    const Vec2 pa = body.at(k, a);
    const Vec2 pb = body.at(k, b);
    const Vec2 ab = pb - pa;
    const double ab2 = ab.squaredNorm();
    // Bound first: the centres within reach of each sweep's bounding circle give the farthest d
    // it could block; the exact test runs farthest bound first and stops below `worst`.
    candidates.clear();
    for (const Sweep * sw : near) {
      double margin = p.clearance_m + sw->allowance_m;
      if (sw->kind != kConnector && std::abs(cross(lane_t, sw->dir)) <= kParallelSin) {
        margin = sw->kind == kTurnOffLane ? kAlongsideOffLaneM : 0.0;
      }
      const Vec2 w = pa - sw->centre;
      const double reach = body_radius + sw->radius + margin;
      double u0 = 0.0;
      double u1 = 1.0;
      if (ab2 > 0.0) {
        const double bq = w.dot(ab) / ab2;
        const double disc = bq * bq - (w.squaredNorm() - reach * reach) / ab2;
        if (disc < 0.0) {
          continue;
        }
        u0 = std::max(0.0, -bq - std::sqrt(disc));
        u1 = std::min(1.0, -bq + std::sqrt(disc));
        if (u0 > u1) {
          continue;
        }
      } else if (w.norm() > reach) {
        continue;
      }
      double d_bound = std::max(sign * (a + u0 * (b - a) - origin_s),
                                sign * (a + u1 * (b - a) - origin_s)) - hl;
      // Along the piece the body reaches hl + margin from its centre: it cannot touch the sweep
      // once its centre is further back than that from the sweep's nearest extent.
      double lo = std::numeric_limits<double>::infinity();
      double hi = -lo;
      for (std::size_t i = 0; i < sw->hull.size(); ++i) {
        const double x = (sw->hull[i] - pa).dot(t);
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
      d_bound = std::min(d_bound, sign < 0.0 ? origin_s - a - lo + margin
                                             : a + hi - origin_s + margin);
      if (d_bound < 0.0) {
        continue;
      }
      candidates.push_back({d_bound, margin, sw});
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate & x, const Candidate & y) { return x.d_bound > y.d_bound; });
    // The body centred at the origin, mirrored: still counter-clockwise, and symmetric.
    const Polygon minus_body = rectangle(Vec2::Zero(), t, hl, hw);
    for (const Candidate & cand : candidates) {
      if (cand.d_bound <= worst) {
        break;
      }
      // The body centred at c overlaps the sweep iff c is in the convex set sweep (-) body, and
      // comes within the margin of it iff c is within the margin of that set.
      const Polygon forbidden = minkowski_sum(cand.sweep->hull, minus_body);
      double t0 = 0.0;
      double t1 = 0.0;
      if (forbidden.size() < 3 || !clip_segment_grown(forbidden, cand.margin, pa, pb, t0, t1)) {
        continue;
      }
      for (const double tt : {t0, t1}) {
        worst = std::max(worst, sign * (a + tt * (b - a) - origin_s) - hl);
      }
    }
  }
  return std::min(worst, cap);
}

}  // namespace

namespace
{

// Direction of a lane's polyline over its first (or last) `piece_m`.
Vec2 lane_direction(const GeometricGraph & gg, const TgEdge & lane, bool at_end, double piece_m)
{
  const auto & ids = lane.gg_nodes;
  const auto at = [&](std::size_t k) { return gg.node(ids[at_end ? ids.size() - 1 - k : k]).position; };
  const Vec2 tip = at(0);
  Vec2 far = tip;
  for (std::size_t k = 1; k < ids.size() && (far - tip).norm() < piece_m; ++k) {
    far = at(k);
  }
  const Vec2 d = at_end ? tip - far : far - tip;
  return d.norm() > 1e-9 ? Vec2(d / d.norm()) : Vec2(1.0, 0.0);
}

}  // namespace

namespace
{

// The turn-round setback of the in-lanes of dead end `node` (see
// LaneCrossroadLimits::turn_round_setback_m): the U-turn's driven line is a forward-only loop
// (RoundingOptions::u_turn_radius_m) that leaves the in-lane before its end, swings across
// both lanes and comes back on the out-lane. A car of the in-lane must keep the clearance from
// the arcs and not overlap the way out (which runs alongside); what the loop drives on the
// in-lane itself is where a follower would be.
void solve_turn_round(const TopologicalGraph & tg, const std::vector<Path> & lanes,
                      const TgNode & node, const StopLineParams & p, std::vector<LaneCrossroadLimits> & limits)
{
  for (const std::uint32_t in : node.in_edges) {
    for (const std::uint32_t out : node.out_edges) {
      const TgEdge & ei = tg.edge(in);
      const Path & li = lanes[in];
      const Path & lo = lanes[out];
      if (!tg.is_u_turn(in, out) || li.pieces() < 3 || lo.pieces() < 3) {
        continue;
      }
      const Through t = polygon_through(in, out, li, lo);
      std::vector<PassSpan> neighbours;
      if (tg.node(ei.from).is_crossroad()) {
        neighbours.push_back({t.path.s[1], t.path.s[1]});
        const double end = t.path.s[t.path.s.size() - 2];
        neighbours.push_back({end, end});
      }
      const Through loop = driven_through(t, neighbours, p);
      const double L = p.car_length_m;
      // The loop: the run of pieces off the lanes around the connector (a bend of the lanes
      // further back is rounded off them too, and the car of the in-lane drives it as well).
      // The loop's first swing crosses the lane's line: only a stretch on the lane as long as a
      // car ends it.
      const Path & line = loop.path;
      std::size_t first = 0;
      while (first < line.pieces() && line.s[first + 1] <= loop.entry_s) {
        ++first;
      }
      if (first >= line.pieces()) {
        limits[in].turn_round_rejoin_m = lane_span_m(lo);  // never back on it
        continue;
      }
      std::size_t last = first;
      auto on_the_lane = [&](std::size_t k) {
        double run = 0.0;
        for (std::size_t j = k; j < line.pieces() && line.connector[j] == kLane && run < L; ++j) {
          run += line.s[j + 1] - line.s[j];
        }
        for (std::size_t j = k; j-- > 0 && line.connector[j] == kLane && run < L;) {
          run += line.s[j + 1] - line.s[j];
        }
        return line.connector[k] == kLane && run >= L;
      };
      while (first > 0 && !on_the_lane(first - 1)) {
        --first;
      }
      while (last + 1 < line.pieces() && !on_the_lane(last + 1)) {
        ++last;
      }
      LaneCrossroadLimits & lim = limits[in];
      const double out_len = lane_span_m(lo);
      const double rejoin =
        last + 1 < line.pieces() ? loop.sigma_at(line.s[last + 1]) - loop.poly_exit_s : out_len;
      lim.turn_round_rejoin_m = std::max(lim.turn_round_rejoin_m, std::clamp(rejoin, 0.0, out_len));
      const std::vector<Sweep> sweeps = sweeps_of(loop, line.s[first], line.s[last + 1], p);
      std::vector<const Sweep *> obstacles;
      for (const Sweep & sw : sweeps) {
        obstacles.push_back(&sw);
      }
      // A loop reaches further back than a crossroad's turns: twice the stop lines' cap.
      const double cap = std::min(2.0 * p.max_setback_m, lane_span_m(li));
      const double d = farthest_blocked(li, li.s[li.s.size() - 2], -1.0, cap, obstacles, p);
      lim.turn_round_capped = lim.turn_round_capped || d >= cap;
      lim.turn_round_setback_m = std::max(lim.turn_round_setback_m, d < 0.0 ? 0.0 : std::min(d + kEpsM, cap));
    }
  }
}

}  // namespace

bool turns_in_a_loop(const GeometricGraph & gg, const TopologicalGraph & tg, std::uint32_t in,
                     std::uint32_t out)
{
  const double piece = RoundingOptions{}.min_piece_m;
  const Vec2 a = lane_direction(gg, tg.edge(in), true, piece);
  const Vec2 b = lane_direction(gg, tg.edge(out), false, piece);
  return a.dot(b) < std::cos(2.0 * core::kPi / 3.0);
}

bool is_regular_turn(const GeometricGraph & gg, const TopologicalGraph & tg, std::uint32_t in,
                     std::uint32_t out)
{
  return !tg.is_u_turn(in, out) && !turns_in_a_loop(gg, tg, in, out);
}

RoundingOptions driven_rounding(const StopLineParams & p)
{
  RoundingOptions o;
  o.max_corner_offset_m = p.corner_offset_m;
  o.street_corner_offset_m = p.street_corner_offset_m;
  o.u_turn_radius_m =
    p.u_turn_radius_factor * p.wheelbase_m / std::tan(std::clamp(p.max_steer_rad, 1e-3, 1.5));
  o.min_corner_radius_m = o.u_turn_radius_m;
  return o;
}

double turn_allowance_m(const StopLineParams & p, double chord_m, double turn_rad)
{
  const double turn = std::abs(turn_rad);
  if (turn < 1e-3 || p.wheelbase_m <= 0.0) {
    return 0.0;
  }
  const double r_min = p.wheelbase_m / std::tan(std::clamp(p.max_steer_rad, 1e-3, 1.5));
  const double r_arc = chord_m / (2.0 * std::sin(0.5 * std::min(turn, core::kPi)));
  const double r = std::max(r_arc, r_min);
  return std::sqrt(r * r + p.wheelbase_m * p.wheelbase_m) - r;
}

namespace
{

// The lines cars drive through two crossroads joined by a lane shorter than
// StopLineParams::cluster_lane_m, in-lane -> short lane -> out-lane, by the crossroad they pass
// (each such line under both). The owners decide a car's pass of both as one, so the car does
// not stop on the short lane, and its corridor turns over both corners at once, which neither
// crossroad's own paths show (Krems 149/139, N = 100 seed 4: a car crossing both touched one
// standing at its stop line on lane 422 of 139).
bool joins_a_cluster(const TopologicalGraph & tg, std::uint32_t lane, const StopLineParams & p)
{
  const TgEdge & e = tg.edge(lane);
  return p.driven_lines && e.lane_length_m < p.cluster_lane_m && tg.node(e.from).is_crossroad() &&
         tg.node(e.to).is_crossroad();
}

std::vector<std::vector<Through>> paths_through_clusters(const GeometricGraph & gg, const TopologicalGraph & tg,
                                                         const std::vector<Path> & lanes,
                                                         const StopLineParams & p)
{
  std::vector<std::vector<Through>> by_node(tg.num_nodes());
  for (std::uint32_t m = 0; m < tg.num_edges(); ++m) {
    const TgEdge & em = tg.edge(m);
    const Path & lm = lanes[m];
    if (!joins_a_cluster(tg, m, p) || lm.pieces() < 3) {
      continue;
    }
    for (const std::uint32_t in : tg.node(em.from).in_edges) {
      for (const std::uint32_t out : tg.node(em.to).out_edges) {
        const Path & li = lanes[in];
        const Path & lo = lanes[out];
        if (li.pieces() < 3 || lo.pieces() < 3 || !is_regular_turn(gg, tg, in, m) || !is_regular_turn(gg, tg, m, out) ||
            tg.is_u_turn(in, out)) {
          continue;
        }
        PassSpan on_m{0.0, 0.0};
        Through t = polygon_through(in, out, li, lo, &lm, &on_m);
        t.via = m;
        // The off-tracking of the sharper of the two corners (a left then a right turn nets
        // out to no turn at all).
        const double h_in = li.heading(li.pieces() - 2);
        const double h_via = lm.heading(1);
        const double h_out = lo.heading(1);
        t.allowance_m =
          p.off_tracking
            ? std::max(turn_allowance_m(p, on_m.entry_s_m - t.entry_s, core::angle_diff(h_via, h_in)),
                       turn_allowance_m(p, t.exit_s - on_m.exit_s_m, core::angle_diff(h_out, h_via)))
            : 0.0;
        // Both crossroads as the car's itinerary has them (the span over both is added by
        // driven_through), and the ones at the far ends of the in- and out-lane.
        std::vector<PassSpan> neighbours{{t.entry_s, on_m.entry_s_m}, {on_m.exit_s_m, t.exit_s}};
        if (tg.node(tg.edge(in).from).is_crossroad()) {
          neighbours.push_back({t.path.s[1], t.path.s[1]});
        }
        if (tg.node(tg.edge(out).to).is_crossroad()) {
          const double end = t.path.s[t.path.s.size() - 2];
          neighbours.push_back({end, end});
        }
        const Through joined = driven_through(t, neighbours, p);
        by_node[em.from].push_back(joined);
        by_node[em.to].push_back(joined);
      }
    }
  }
  return by_node;
}

}  // namespace

std::vector<LaneCrossroadLimits> compute_crossroad_limits(const GeometricGraph & gg,
                                                          const TopologicalGraph & tg,
                                                          const StopLineParams & p)
{
  std::vector<LaneCrossroadLimits> limits(tg.num_edges());
  const double L = p.car_length_m;
  const double ext = L;
  std::vector<Path> lanes(tg.num_edges());
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    lanes[e] = lane_path(gg, tg.edge(e), ext);
  }
  auto lane_len = [&](std::uint32_t e) { return lane_span_m(lanes[e]); };

  const std::vector<std::vector<Through>> joined = paths_through_clusters(gg, tg, lanes, p);
  // One crossroad's stop lines and clearing points.
  auto solve_crossroad = [&](std::uint32_t v) {
    const TgNode & node = tg.node(v);
    // The paths (polygon_through), each with its turn allowance.
    std::vector<Through> paths;
    for (const std::uint32_t in : node.in_edges) {
      for (const std::uint32_t out : node.out_edges) {
        if (!p.include_u_turns && tg.is_u_turn(in, out)) {
          continue;
        }
        const Path & li = lanes[in];
        const Path & lo = lanes[out];
        if (li.pieces() < 3 || lo.pieces() < 3) {
          continue;
        }
        Through t = polygon_through(in, out, li, lo);
        const double h_in = li.heading(li.pieces() - 2);
        const double h_out = lo.heading(1);
        t.allowance_m =
          p.off_tracking
            ? turn_allowance_m(p, t.exit_s - t.entry_s, core::angle_diff(h_out, h_in))
            : 0.0;
        paths.push_back(std::move(t));
      }
    }
    // And the lines cars drive along them (not U-turns nor turn loops: see
    // StopLineParams::driven_lines).
    if (p.driven_lines) {
      const std::size_t polygons = paths.size();
      for (std::size_t i = 0; i < polygons; ++i) {
        if (!is_regular_turn(gg, tg, paths[i].in, paths[i].out)) {
          continue;
        }
        // The in-lane starts at the path's second point (after the extension), the out-lane
        // ends at its last but one.
        const Path & path = paths[i].path;
        std::vector<PassSpan> neighbours;
        if (tg.node(tg.edge(paths[i].in).from).is_crossroad()) {
          neighbours.push_back({path.s[1], path.s[1]});
        }
        if (tg.node(tg.edge(paths[i].out).to).is_crossroad()) {
          const double end = path.s[path.s.size() - 2];
          neighbours.push_back({end, end});
        }
        paths.push_back(driven_through(paths[i], neighbours, p));
      }
    }
    paths.insert(paths.end(), joined[v].begin(), joined[v].end());

    // Fixed point: the sweeps run from the stop lines to the clearing points, which only grow.
    // Where lanes themselves overlap (carriageways meeting at a small angle, lanes shorter than
    // the setback) the stop line and the clearing point of the two lanes chase each other
    // outwards; once one hits its cap it is solved against the turns (connector sweeps) alone,
    // flagged, and the crossroad is solved again from scratch. Each restart caps one more lane,
    // so this ends.
    for (bool restart = true; restart;) {
      restart = false;
      for (const std::uint32_t in : node.in_edges) {
        limits[in].stop_setback_m = 0.0;
      }
      for (const std::uint32_t out : node.out_edges) {
        limits[out].clear_advance_m = 0.0;
      }
      // Windows already swept, per path: a round only tests the lanes against what the
      // windows grew by (limits only grow, so what was blocked stays blocked).
      std::vector<double> done0(paths.size(), std::numeric_limits<double>::infinity());
      std::vector<double> done1(paths.size(), -std::numeric_limits<double>::infinity());
      bool changed = true;
      for (int round = 0; changed && !restart; ++round) {
        changed = false;
        std::vector<std::pair<std::uint32_t, bool>> moved;  // (lane, is_stop) that grew
        std::vector<Sweep> all;
        for (std::size_t i = 0; i < paths.size(); ++i) {
          const Through & t = paths[i];
          const double w0 = t.r_at(t.poly_entry_s - limits[t.in].stop_setback_m) - 0.5 * L;
          const double w1 = t.r_at(t.poly_exit_s + limits[t.out].clear_advance_m) + 0.5 * L;
          std::vector<Sweep> sw;
          if (done0[i] > done1[i]) {  // first round: the whole window
            sw = sweeps_of(t, w0, w1, p);
          } else {
            sw = sweeps_of(t, w0, done0[i], p);
            auto ahead = sweeps_of(t, done1[i], w1, p);
            sw.insert(sw.end(), ahead.begin(), ahead.end());
          }
          done0[i] = w0;
          done1[i] = w1;
          all.insert(all.end(), sw.begin(), sw.end());
        }
        // One lane: its stop line (is_stop) or its clearing point. Returns false when it hit
        // the cap for the first time.
        auto solve = [&](std::uint32_t e, bool is_stop) {
          LaneCrossroadLimits & lim = limits[e];
          bool & capped = is_stop ? lim.stop_capped : lim.clear_capped;
          double & value = is_stop ? lim.stop_setback_m : lim.clear_advance_m;
          std::vector<const Sweep *> obstacles;
          // The lines through a cluster count for the stop lines of its other lanes: a car on the
          // short lane between its two crossroads is on its way through both, and does not wait
          // there unless a decision on both failed (that lane keeps the limits of each crossroad
          // alone); clearing points are solved against each crossroad's own paths.
          const bool cluster_lane = joins_a_cluster(tg, e, p);
          for (const Sweep & sw : all) {
            if ((is_stop ? sw.in : sw.out) != e && (sw.via == kInvalidId || (is_stop && !cluster_lane)) &&
                (sw.kind != kLane || !capped)) {
              obstacles.push_back(&sw);
            }
          }
          const Path & body = lanes[e];
          if (body.pieces() < 3) {
            return true;  // a degenerate lane: nowhere to stand
          }
          const double cap = std::min(p.max_setback_m, lane_len(e));
          const double origin = is_stop ? body.s[body.s.size() - 2] : body.s[1];
          const double sign = is_stop ? -1.0 : 1.0;
          double d = farthest_blocked(body, origin, sign, cap, obstacles, p);
          bool at_cap = d >= cap;
          // A car standing on the line it drives (its own turn's arc may start before the stop
          // line), measured back in the polygon's arc length.
          for (const Through & t : paths) {
            if (!t.driven || (is_stop ? t.in : t.out) != e) {
              continue;
            }
            const double o = is_stop ? t.entry_s : t.exit_s;
            // The cap on the driven line: where the polygon's measure reaches it.
            const double cap_r = is_stop ? o - t.r_at(t.poly_entry_s - cap)
                                         : t.r_at(t.poly_exit_s + cap) - o;
            const double dr = farthest_blocked(t.path, o, sign, cap_r, obstacles, p);
            if (dr < 0.0) {
              continue;
            }
            const double dp =
              is_stop ? t.poly_entry_s - t.sigma_at(o - dr) : t.sigma_at(o + dr) - t.poly_exit_s;
            at_cap = at_cap || dr >= cap_r || dp >= cap;
            d = std::max(d, std::min(dp, cap));
          }
          if (at_cap && !capped) {
            capped = true;
            return false;
          }
          const double want = d < 0.0 ? 0.0 : std::min(d + kEpsM, cap);
          if (want > value + 1e-6) {
            value = want;
            changed = true;
            moved.emplace_back(e, is_stop);
          }
          return true;
        };
        for (const std::uint32_t in : node.in_edges) {
          restart = restart || !solve(in, true);
        }
        for (const std::uint32_t out : node.out_edges) {
          restart = restart || !solve(out, false);
        }
        if (changed && !restart && round + 1 >= kMaxRounds) {
          // Still creeping outwards: treat the lanes that moved as lanes that overlap (if they
          // all are already, keep what we have: capped lanes do not move after their first
          // round, so this does not happen, but it must not loop).
          for (const auto & [e, is_stop] : moved) {
            bool & capped = is_stop ? limits[e].stop_capped : limits[e].clear_capped;
            restart = restart || !capped;
            capped = true;
          }
          changed = false;
        }
      }
    }
  };
  // A joined line's window reaches from the stop line at one crossroad of its cluster to the
  // clearing point at the other, and its sweep counts at both: the crossroads of clusters are
  // solved again, from the others' limits, until none moves (the others depend on their own
  // lanes' limits only). A solve is a function of the limits it reads at the far ends of its
  // joined lines (and of its own caps, which a solve with the same inputs leaves as they are),
  // so a crossroad whose far ends did not move since its last solve is not solved again: each
  // solve is the bulk of a city's load.
  auto joined_ends = [&](std::uint32_t v) {
    std::vector<double> ends;
    ends.reserve(2 * joined[v].size());
    for (const Through & t : joined[v]) {
      ends.push_back(limits[t.in].stop_setback_m);
      ends.push_back(limits[t.out].clear_advance_m);
    }
    return ends;
  };
  std::vector<std::vector<double>> ends_solved(tg.num_nodes());
  for (std::uint32_t v = 0; v < tg.num_nodes(); ++v) {
    if (tg.node(v).is_dead_end()) {
      solve_turn_round(tg, lanes, tg.node(v), p, limits);
    }
    if (tg.node(v).is_crossroad()) {
      solve_crossroad(v);
      ends_solved[v] = joined_ends(v);
    }
  }
  for (int round = 1; round < kMaxClusterRounds; ++round) {
    bool solved_again = false;
    for (std::uint32_t v = 0; v < tg.num_nodes(); ++v) {
      if (joined[v].empty() || joined_ends(v) == ends_solved[v]) {
        continue;
      }
      solve_crossroad(v);
      ends_solved[v] = joined_ends(v);
      solved_again = true;
    }
    if (!solved_again) {
      break;
    }
  }
  return limits;
}

}  // namespace coopnav::map
