#pragma once
/// The object's exact outline, and the contacts of eqs (2)-(8) measured on it.
///
/// The raster O drives the generator (Algorithm 1's forces); what Q and the closure metrics are
/// computed from is the outline itself, clipped against each link's inner strip A_n. In a link's
/// frame, s runs along the link from its joint (0) to its tip (L_n) and the penetration u runs
/// across A_n from its face toward the object (0) to the link's axis (h). At each s the
/// penetration profile p(s) is the deepest object point in A_n there (0 where A_n holds none).
/// With the contact depth δ, a point of the link presses on the object with the weight
/// w(s) = clamp(p(s) / δ - 1, 0, 1): nothing until the object is δ deep, fully from 2δ. Every
/// contact number below is an integral of that profile, so each is continuous in the pose.

#include <array>
#include <optional>
#include <vector>

#include "grasp/core/geometry.h"
#include "grasp/core/hand.h"

namespace grasp {

/// Where the object presses on a link (object frame, mm).
struct Contact {
  Vec2 center;            ///< point of the link's inner face at s_c, the contact's centre
  double l_mid_mm = 0;    ///< ℓ_mid: |s_c - L_n / 2|, s_c the w-weighted mean of s
  double length_mm = 0;   ///< ℓ_c: ∫ w(s) ds over the link, the length pressed firmly
  double area_mm2 = 0;    ///< area of the object inside A_n
  double depth_mm = 0;    ///< deepest penetration max p(s), clipped to h
  double weight = 0;      ///< κ = max w(s) in (0, 1]: how firmly the link touches
  double s_begin_mm = 0;  ///< first and last s where w > 0 (the pressed span)
  double s_end_mm = 0;
};
/// By link id; empty where the link does not touch (no point of A_n deeper than δ).
using Contacts = std::array<std::optional<Contact>, kLinkCount>;

/// A piece of the outline inside a strip, in the link's (s, u) frame, with the object's inward
/// unit normal in the object frame.
struct StripSegment {
  Vec2 a, b;  ///< (s, u) of the ends
  Vec2 inward;
};

/// A simple polygon with two indexes of its edges, so that queries touch the edges near a strip
/// rather than all of them: horizontal bands (the point test's ray) and a grid of square cells
/// (the strips, which lie at any angle).
class Outline {
 public:
  /// poly: a cleaned simple polygon (either orientation), in the frame the links are given in.
  explicit Outline(Polygon poly);
  const Polygon& polygon() const { return poly_; }
  /// Even-odd point-in-polygon test.
  bool contains(Vec2 p) const;
  /// The outline inside the strip {base + s dir + t normal: s in [0, length], t in [t0, t1]},
  /// as (s, u) segments with u = t1 - t (u = 0 on the side t = t1).
  std::vector<StripSegment> clip_to_strip(Vec2 base, Vec2 dir, Vec2 normal, double length,
                                          double t0, double t1) const;
  /// s-intervals of the line {base + s dir + t normal: s in [0, length]} that lie inside the
  /// object, sorted.
  std::vector<std::array<double, 2>> inside_intervals(Vec2 base, Vec2 dir, Vec2 normal,
                                                      double length, double t) const;
  /// What a link's contact reads (measure_contacts): clip_to_strip(base, dir, normal, length, 0,
  /// h) into segments and inside_intervals(base, dir, normal, length, 0) into axis, in one pass
  /// over the edges, into buffers a caller keeps.
  struct StripScratch {
    std::vector<StripSegment> segments;
    std::vector<std::array<double, 2>> axis;
    std::vector<double> cuts;
  };
  void strip_and_axis(Vec2 base, Vec2 dir, Vec2 normal, double length, double h,
                      StripScratch& scratch) const;

 private:
  template <typename F>
  void for_edges_in_rows(double y0, double y1, F&& f) const;
  /// Calls f(cell index) for every grid cell that the convex polygon q (or a segment: N = 2)
  /// may reach (a point on a cell's border is in both cells).
  template <std::size_t N, typename F>
  void for_cells(const std::array<Vec2, N>& q, F&& f) const;
  /// Calls f(edge id) once for every edge that may meet the convex quadrilateral q.
  template <typename F>
  void for_edges_near(const std::array<Vec2, 4>& q, F&& f) const;
  /// The columns [first, last] of grid cells that x in [x_lo, x_hi] may reach (a point on a
  /// cell's border is in both cells); first > last when none (x_lo > x_hi or off the grid).
  std::array<int, 2> columns_between(double x_lo, double x_hi) const;
  /// Edge k's ends in the frame (origin, dir, normal): (s, t) = (dot(p - origin, dir),
  /// dot(p - origin, normal)).
  std::array<Vec2, 2> edge_in_frame(std::size_t k, Vec2 origin, Vec2 dir, Vec2 normal) const;
  /// Edge k's part of clip_to_strip, from its ends a, b in the strip's frame.
  void strip_piece(std::size_t k, Vec2 a, Vec2 b, double length, double t0, double t1,
                   std::vector<StripSegment>& out) const;
  /// Where edge k (its ends at ta, tb across the line start + s dir) crosses the line, when in
  /// (0, length): a cut of inside_intervals. And the intervals from the sorted cuts.
  void axis_cut(std::size_t k, double ta, double tb, Vec2 start, Vec2 dir, double length,
                std::vector<double>& cuts) const;
  void axis_intervals(Vec2 start, double length, std::vector<double>& cuts,
                      std::vector<std::array<double, 2>>& out) const;
  /// The grid row of height y, clamped to the grid.
  int row_of(double y) const;
  Polygon poly_;
  double sign_ = 1;           ///< +1 when counter-clockwise: the interior lies left of each edge
  std::vector<Vec2> inward_;  ///< edge k's unit inward normal ({0, 0} for a zero-length edge)
  double y_min_ = 0, band_h_ = 1;
  std::vector<std::vector<int>> bands_;  ///< edge ids (edge k: vertex k to k + 1) per band
  Vec2 grid_min_;                        ///< the grid's lower left corner
  double cell_ = 1;                      ///< a cell's side, mm
  double per_cell_ = 1;                  ///< 1 / cell_
  Box box_;                              ///< the polygon's bounding box
  int columns_ = 1, rows_ = 1;
  std::vector<int>
      cell_begin_;  ///< cell c's edges: cell_edges_[cell_begin_[c], [c + 1]), rows first
  std::vector<int> cell_edges_;
};

/// Every link's contact with the object (eqs 2-8's inputs) for depth δ = contact_depth_mm.
Contacts measure_contacts(const Outline& object, const std::array<LinkFrame, kLinkCount>& links,
                          double strip_mm, double contact_depth_mm);
/// measure_contacts into out, link first and on in id order (wrapping round), stopping with
/// false at the first contact deeper than max_depth_mm (out then holds the links measured so
/// far); true when none is.
bool measure_contacts_within(const Outline& object, const std::array<LinkFrame, kLinkCount>& links,
                             double strip_mm, double contact_depth_mm, double max_depth_mm,
                             int first, Contacts& out);

/// Link id ranges of the three parts that an enveloping grasp touches the object with.
bool touches_palm(const Contacts& c);
bool touches_index(const Contacts& c);
bool touches_thumb(const Contacts& c);
/// Palm, index finger and thumb all touch: an enveloping grasp.
bool enveloping(const Contacts& c);

}  // namespace grasp
