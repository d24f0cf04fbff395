// The sizes the object-centric hybrid SAC's pieces agree on (no other include: the networks and
// the features both read it).
#pragma once

namespace ortamp::object_sac {

inline constexpr int kFeatures = 6;    // per-object features (object_features.h)
inline constexpr int kContinuous = 4;  // a_c1 (2 base positions) and a_c2 (place x, y)

}  // namespace ortamp::object_sac
