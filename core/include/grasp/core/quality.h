#pragma once
/// The grasp quality metric Q of section 2, eqs (1)-(8).

#include <array>
#include <optional>

#include "grasp/core/hand.h"
#include "grasp/core/raster.h"

namespace grasp {

/// Constants of eqs (5) and (6). Angles in degrees, contact lengths in mm.
struct QualityParams {
  double s_ind = 0.022;  ///< S_ind, per degree (eq. 5)
  double s_th = 0.022;   ///< S_th, per degree (eq. 6)
  double s_p = 0.005;    ///< S_p, per mm of contact length (eq. 6)
  Problem validate() const;
};

/// Where the object touches a link: measured from the overlap of O and A_n.
struct Contact {
  Vec2 center;           ///< coverage-weighted centroid of the overlap, mm (object frame)
  double l_mid_mm = 0;   ///< ℓ_mid: distance along the link from contact centre to link centre
  double length_mm = 0;  ///< ℓ_c: extent of the overlap along the link, clipped to L_n
  double area_mm2 = 0;   ///< overlap area
};
using Contacts = std::array<std::optional<Contact>, kLinkCount>;

/// Q and its parts.
struct QualityTerms {
  std::array<double, kLinkCount> w = {};  ///< w_n of eqs (2)-(4), (7), (8); w_3 unused
  double xi_index = 0;                    ///< ξ_ind, eq. (5)
  double xi_thumb = 0;                    ///< ξ_th, eq. (6)
  double q = 0;                           ///< Q = ξ_ind ξ_th, eq. (1)
};

/// 1 - ℓ_mid / L_mid for a link, 0 without contact (the term of eqs 2-4, 7, 8).
double centrality(const HandModel& hand, int link, const std::optional<Contact>& c);

/// Eqs (1)-(8) from joint angles and contacts alone.
QualityTerms quality(const HandModel& hand, const std::array<double, kLinkCount>& joint_deg,
                     const Contacts& contacts, const QualityParams& params);

/// Measures the contact of every link: overlap of O with each inner strip A_n.
Contacts measure_contacts(const ObjectImage& object,
                          const std::array<LinkFrame, kLinkCount>& links);

}  // namespace grasp
