// Plausibility of a block before it is adjusted, and of a solve after it
// (issue "nothing lost"): cheap checks of the start values that turn
// meaningless input into one clear refusal instead of a σ0 of thousands, and
// a solve that went non-finite into a message naming what went first.
//
// Refused (false, *error), as "FILE:LINE: ..." where the observation's table
// is known (Block::observation_file), else "point P in image I: ...":
//   - a coordinate (a point's X̄, a control point's reference, an image's
//     projection centre in X̄) not finite or beyond kMaxCoordinate;
//   - a model parameter not finite, beyond kMaxParameter, or outside its
//     model's domain (Model::CheckParams: a principal distance <= 0, ...);
//   - an observation whose x'_k or σ is not finite, or whose whitened residual
//     at the start values |v/σ| exceeds kMaxStartResidual (it would overflow
//     the cost);
//   - an image every observed point of which lies behind its sensor
//     (TakingModel::InFront), or a block where more than half of all
//     observations do.
// Warned (one line each, in *warnings, at most kMaxWarnings and a count):
//   - a point behind every image that observes it.

#ifndef UNIAT_ADJUST_PLAUSIBILITY_H_
#define UNIAT_ADJUST_PLAUSIBILITY_H_

#include <string>
#include <vector>

#include "adjust/block.h"

namespace uniat::adjust {

inline constexpr double kMaxCoordinate = 1e9;     // object units (m): beyond the solar system's use
inline constexpr double kMaxParameter = 1e15;     // any model parameter, in its own unit
inline constexpr double kMaxStartResidual = 1e12;  // |v/σ| at the start values
inline constexpr int kMaxWarnings = 10;

// Where observation k comes from, for messages: "FILE:LINE" or
// "point P in image I".
std::string ObservationPlace(const Block& block, int k);

// The start-value checks above.
bool CheckStartValues(const Block& block, std::vector<std::string>* warnings, std::string* error);

// After a solve whose cost or evaluation went non-finite: the first model
// parameter, point or observation that is not finite at the block's current
// state, as a message ("" if everything is finite there).
std::string FirstNonFinite(const Block& block);

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_PLAUSIBILITY_H_
