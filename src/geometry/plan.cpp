#include "geometry/plan.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bullseye {

double Plan::totalLength() const {
  double total = 0.0;
  for (const Arc& section : sections_)
    total += section.length;
  return total;
}

Pose Plan::insertionPose() const {
  if (sections_.empty())
    throw std::logic_error("insertionPose() of an empty plan");
  return sections_.front().start;
}

Pose Plan::endPose() const {
  if (sections_.empty())
    throw std::logic_error("endPose() of an empty plan");
  return sections_.back().end();
}

PlanSample Plan::sampleAt(double s) const {
  if (sections_.empty())
    throw std::logic_error("sampleAt() of an empty plan");
  s = std::clamp(s, 0.0, totalLength());
  double section_start = 0.0;
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const Arc& section = sections_[i];
    const bool last = i + 1 == sections_.size();
    if (s <= section_start + section.length || last) {
      const double local = std::min(s - section_start, section.length);
      return {s, static_cast<int>(i), section.poseAt(local)};
    }
    section_start += section.length;
  }
  return {s, 0, sections_.front().start};  // unreachable: the last section always matches
}

std::vector<PlanSample> Plan::sample(double step) const {
  if (!(step > 0.0) || !std::isfinite(step)) {
    throw std::invalid_argument("plan sampling step must be a positive number of mm");
  }
  std::vector<PlanSample> samples;
  double section_start = 0.0;
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const Arc& section = sections_[i];
    const auto steps = static_cast<long>(std::ceil(section.length / step - 1e-9));
    for (long k = 0; k < steps; ++k) {
      const double local = static_cast<double>(k) * step;
      samples.push_back({section_start + local, static_cast<int>(i), section.poseAt(local)});
    }
    section_start += section.length;
  }
  if (!sections_.empty()) {
    samples.push_back({section_start, static_cast<int>(sections_.size()) - 1, endPose()});
  }
  return samples;
}

Plan Plan::tail(double s) const {
  if (sections_.empty())
    return {};
  const PlanSample at = sampleAt(s);
  double section_start = 0.0;
  for (int i = 0; i < at.section; ++i)
    section_start += sections_[static_cast<std::size_t>(i)].length;
  const Arc& first = sections_[static_cast<std::size_t>(at.section)];
  const double local = std::clamp(at.arc_length - section_start, 0.0, first.length);
  Plan rest;
  rest.append(Arc{first.poseAt(local), first.radius, first.length - local, 0.0});
  for (std::size_t i = static_cast<std::size_t>(at.section) + 1; i < sections_.size(); ++i) {
    rest.append(sections_[i]);
  }
  return rest;
}

Plan Plan::reversed() const {
  std::vector<Arc> back;
  back.reserve(sections_.size());
  for (auto it = sections_.rbegin(); it != sections_.rend(); ++it)
    back.push_back(it->reversed());
  return Plan(std::move(back));
}

void Plan::validate(const NeedleParameters& needle, const PlanTolerances& tol) const {
  if (sections_.empty())
    throw std::invalid_argument("plan has no sections");
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const Arc& section = sections_[i];
    std::ostringstream where;
    where << "section " << i + 1 << ": ";
    if (!section.start.position.allFinite() || !isRotation(section.start.rotation, 1e-6)) {
      throw std::invalid_argument(where.str() + "pose is not a finite rigid transform");
    }
    if (!std::isfinite(section.length) || section.length < 0.0) {
      throw std::invalid_argument(where.str() + "length must be finite and >= 0 mm");
    }
    if (!std::isfinite(section.gamma))
      throw std::invalid_argument(where.str() + "gamma is not finite");
    if (!(section.radius >= needle.min_radius_mm - tol.radius_mm)) {
      std::ostringstream msg;
      msg << where.str() << "radius " << section.radius << " mm is below r_min "
          << needle.min_radius_mm << " mm";
      throw std::invalid_argument(msg.str());
    }
    if (i > 0) {
      const Pose previous_end = sections_[i - 1].end();
      const double gap = (previous_end.position - section.start.position).norm();
      const double turn =
          std::acos(std::clamp(previous_end.heading().dot(section.start.heading()), -1.0, 1.0));
      if (gap > tol.position_mm || turn > tol.heading_rad) {
        std::ostringstream msg;
        msg << where.str() << "does not continue section " << i << " (gap " << gap
            << " mm, heading change " << turn << " rad)";
        throw std::invalid_argument(msg.str());
      }
    }
  }
  const double total = totalLength();
  if (total > needle.max_length_mm + tol.length_mm) {
    std::ostringstream msg;
    msg << "plan length " << total << " mm exceeds the needle's maximum " << needle.max_length_mm
        << " mm";
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace bullseye
