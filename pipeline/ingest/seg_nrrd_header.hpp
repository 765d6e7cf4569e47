#pragma once

#include <istream>
#include <string>
#include <vector>

namespace bullseye::pipeline {

// 3D Slicer segmentation (.seg.nrrd): segments from the header's SegmentN_* keys.
struct SegmentInfo {
  std::string id;    // SegmentN_ID
  std::string name;  // SegmentN_Name
  int label_value = 1;
  int layer = 0;
};

// The segments of a .seg.nrrd header read from `in` (the file from its first byte;
// reading stops at the empty line that ends the header). `source` names the file in
// errors. Throws bullseye::InputError for a file that is not NRRD, a non-integer
// label value or layer, or a header without segments. No ITK: fuzzed on its own.
std::vector<SegmentInfo> parseSegmentHeader(std::istream& in, const std::string& source);

}  // namespace bullseye::pipeline
