#pragma once
// An object's outline at sub-pixel precision: the iso-line of the lightly smoothed picture at the
// edge's grey level (marching squares), so that its normals are the object's, not the pixel
// grid's (docs/method.md, "Outlines from images").

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "grasp/core/geometry.h"

namespace grasp::vision::detail {

/// Closed lines where a field sampled at pixel centres ((c + 0.5, r + 0.5), pixel units, y down)
/// crosses `level`, by marching squares with linear interpolation; saddles are decided by the
/// cell's mean. Outside the field counts as below the level, so every line closes.
std::vector<Polygon> iso_lines(const cv::Mat& field, float level);

/// Smoothing of the picture before its iso-line is taken, pixels (Gaussian σ).
inline constexpr double kOutlineSigmaPx = 1.0;
/// Smoothing of the iso-line along itself, pixels (Gaussian σ of arclength): the staircase of an
/// aliased picture leaves ripples as long as its runs; corners are kept.
inline constexpr double kOutlineSmoothingPx = 4.0;
/// A turn sharper than this within 3 px is a corner, kept as a vertex of the outline.
inline constexpr double kCornerDeg = 45.0;
/// The iso-line smoothed along itself within each arc between its corners, resampled every
/// 0.5 px; with `sharpen`, each corner where its two edges meet.
Polygon smooth_outline(const Polygon& loop, bool sharpen = true);
/// Corner i of a loop sampled every `step` px: where lines fitted to its edges 4-8 px away meet,
/// or the sample itself when they are not straight or meet more than 3 px from it. When they
/// meet, the samples of `edges` (q smoothed) up to 8 px on either side are put onto those lines.
Vec2 sharp_corner(const Polygon& q, int i, double step, Polygon* edges = nullptr);
/// Douglas-Peucker simplification of a closed polygon (tolerance in its units), in doubles.
Polygon simplify(const Polygon& closed, double tolerance);
/// Douglas-Peucker tolerance of the iso-line, pixels.
inline constexpr double kOutlineTolerancePx = 0.05;

/// The sub-pixel outline (pixel units, image frame, within the image) of one region of a picture.
/// gray: the 8-bit picture thresholded; objects: 255 on every object pixel; contour: the region's
/// outer pixel contour (cv::findContours), whose inside is the region with its holes filled;
/// light: the object is the light class. The outline is simple: a smoothing or sharpening step
/// that would fold it onto itself is left out. The edge lies at `level` (a grey level) when given,
/// else halfway between the mean grey of the region and of the background around it; other objects
/// and the region's holes do not shape it. Empty when the region is too thin to have one (the
/// caller falls back to its pixel outline).
std::optional<Polygon> subpixel_outline(const cv::Mat& gray, const cv::Mat& objects,
                                        const std::vector<cv::Point>& contour, bool light,
                                        std::optional<double> level);

}  // namespace grasp::vision::detail
