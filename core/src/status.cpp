#include "grasp/core/status.h"

namespace grasp {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid_argument";
    case ErrorCode::kDegenerateObject:
      return "degenerate_object";
    case ErrorCode::kObjectTooLarge:
      return "object_too_large";
    case ErrorCode::kObjectTooSmall:
      return "object_too_small";
    case ErrorCode::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

}  // namespace grasp
