#include "flockmap/dds/convert.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace flockmap::dds {

namespace {

void set(wire::Vec2& w, const core::Vec2& v) {
  w.x(v.x());
  w.y(v.y());
}

core::Vec2 vec(const wire::Vec2& w) { return {w.x(), w.y()}; }

bool finite(const wire::Vec2& w) { return std::isfinite(w.x()) && std::isfinite(w.y()); }

std::string check_agent(std::int32_t a, const Limits& l, const char* what = "agent") {
  if (a < 0 || a >= l.agents) {
    return std::string(what) + " id " + std::to_string(a) + " outside 0.." +
           std::to_string(l.agents - 1);
  }
  return "";
}

std::string fmt_bound(const char* what, double v, double lo, double hi, const char* why) {
  char text[200];
  std::snprintf(text, sizeof text, "%s %.6g outside %.6g..%.6g (%s)", what, v, lo, hi, why);
  return text;
}

std::string check_step(std::int64_t s, const Limits& l) {
  if (s < 0 || s >= l.steps) {
    return "step " + std::to_string(s) + " outside 0.." + std::to_string(l.steps - 1);
  }
  return "";
}

// Rounding room for a bound met with equality (a sum of thousands of terms, a convex
// combination computed as 1 - sum): far below what changes a map, far above rounding.
constexpr double kSlack = 1e-9;

bool within(double v, double lo, double hi) {
  return v >= lo * (1.0 - kSlack) && v <= hi * (1.0 + kSlack);
}

std::string check_variance(double v, int agent, const Limits& l) {
  if (!within(v, l.min_variance(agent), l.max_variance(agent))) {
    return fmt_bound("variance", v, l.min_variance(agent), l.max_variance(agent),
                     "the measurement model's bounds for the agent's sensing range");
  }
  return "";
}

// Cell ids ascending, unique, in range; every parallel sequence as long as `cells`.
std::string check_cells(const std::vector<std::int32_t>& cells, const Limits& l,
                        std::initializer_list<const std::vector<double>*> parallel) {
  for (const auto* p : parallel) {
    if (p->size() != cells.size()) {
      return "sequences of mismatched length (" + std::to_string(cells.size()) + " cells, " +
             std::to_string(p->size()) + " values)";
    }
  }
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (cells[i] < 0 || cells[i] >= l.cells) {
      return "cell id " + std::to_string(cells[i]) + " outside 0.." + std::to_string(l.cells - 1);
    }
    if (i > 0 && cells[i] <= cells[i - 1]) return "cell ids not ascending and unique";
  }
  for (const auto* p : parallel) {
    for (double v : *p) {
      if (!std::isfinite(v)) return "a value is not finite";
    }
  }
  return "";
}

// Membership changes in three parallel sequences (Pose, PoseTrack).
template <class W>
void changes_to_wire(const std::vector<protocol::ViewChange>& changes, W& out) {
  const std::size_t n = changes.size();
  out.change_agent().resize(n);
  out.change_join().resize(n);
  out.change_effective().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.change_agent()[i] = changes[i].agent;
    out.change_join()[i] = changes[i].join;
    out.change_effective()[i] = changes[i].effective;
  }
}

template <class W>
std::string changes_from_wire(const W& w, const Limits& l, std::vector<protocol::ViewChange>& out) {
  const std::size_t n = w.change_agent().size();
  if (w.change_join().size() != n || w.change_effective().size() != n) {
    return "membership change sequences of mismatched length";
  }
  // A genuine agent carries at most a change or two per member.
  if (n > 4 * static_cast<std::size_t>(l.agents) + 8) return "too many membership changes";
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (auto why = check_agent(w.change_agent()[i], l, "membership change of agent");
        !why.empty()) {
      return why;
    }
    if (w.change_effective()[i] < 0 || w.change_effective()[i] > l.steps) {
      return "membership change at step " + std::to_string(w.change_effective()[i]) +
             " outside 0.." + std::to_string(l.steps);
    }
    out[i] = {w.change_agent()[i], w.change_join()[i], w.change_effective()[i]};
  }
  return "";
}

// Handovers of the informed role in three parallel sequences (Pose, PoseTrack,
// LeaderCommand).
template <class W>
void handovers_to_wire(const std::vector<protocol::Handover>& handovers, W& out) {
  const std::size_t n = handovers.size();
  out.handover_from().resize(n);
  out.handover_to().resize(n);
  out.handover_at().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.handover_from()[i] = handovers[i].from;
    out.handover_to()[i] = handovers[i].to;
    out.handover_at()[i] = handovers[i].at;
  }
}

template <class W>
std::string handovers_from_wire(const W& w, const Limits& l, std::vector<protocol::Handover>& out) {
  const std::size_t n = w.handover_from().size();
  if (w.handover_to().size() != n || w.handover_at().size() != n) {
    return "handover sequences of mismatched length";
  }
  // A genuine sender carries a handover or two per informed agent.
  if (n > 2 * static_cast<std::size_t>(l.agents) + 8) return "too many handovers";
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (auto why = check_agent(w.handover_from()[i], l, "handover from agent"); !why.empty()) {
      return why;
    }
    if (w.handover_to()[i] != -1) {
      if (auto why = check_agent(w.handover_to()[i], l, "handover to agent"); !why.empty()) {
        return why;
      }
    }
    if (w.handover_at()[i] < 0 || w.handover_at()[i] > l.steps) {
      return "handover at step " + std::to_string(w.handover_at()[i]) + " outside 0.." +
             std::to_string(l.steps);
    }
    out[i] = {w.handover_from()[i], w.handover_to()[i], w.handover_at()[i]};
  }
  return "";
}

template <class... Checks>
std::string first_failure(const Checks&... checks) {
  for (const std::string* c : {&checks...}) {
    if (!c->empty()) return *c;
  }
  return "";
}

}  // namespace

double Limits::min_variance(int a) const {
  const double r = sensing_range[static_cast<std::size_t>(a)];
  return c_v / (r * r);
}

double Limits::max_variance(int a) const {
  const double r = sensing_range[static_cast<std::size_t>(a)];
  return (r * r + c_v) / (r * r);
}

double Limits::max_confidence(core::Step step) const {
  const core::Step every = std::max(1, sense_every);
  return static_cast<double>(step / every + 1) * max_step_confidence;
}

void set_physical_bounds(Limits& l, const std::vector<double>& ranges, double c_v, bool ratio) {
  l.sensing_range.clear();
  l.c_v = c_v;
  l.max_step_confidence = 1.0;
  if (ranges.empty()) return;
  double widest = 0.0;
  for (int a = 0; a < l.agents; ++a) {
    const double r = ranges[static_cast<std::size_t>(a) % ranges.size()];
    l.sensing_range.push_back(r);
    widest = std::max(widest, r);
  }
  if (ratio) l.max_step_confidence = widest * widest / c_v;
}

void to_wire(const protocol::Pose& m, wire::Pose& out) {
  out.agent(m.agent);
  out.step(m.step);
  set(out.q(), m.q);
  set(out.p(), m.p);
  out.informed(m.informed);
  out.view(m.view);
  changes_to_wire(m.changes, out);
  handovers_to_wire(m.handovers, out);
}

std::string from_wire(const wire::Pose& w, const Limits& l, protocol::Pose& out) {
  std::string why = first_failure(check_agent(w.agent(), l), check_step(w.step(), l));
  if (!why.empty()) return why;
  if (!finite(w.q()) || !finite(w.p())) return "position or velocity not finite";
  if (w.view().size() > static_cast<std::size_t>(l.agents + 7) / 8) {
    return "a view of " + std::to_string(w.view().size()) + " bytes (at most " +
           std::to_string((l.agents + 7) / 8) + ")";
  }
  out.agent = w.agent();
  out.step = w.step();
  out.q = vec(w.q());
  out.p = vec(w.p());
  out.informed = w.informed();
  out.view = w.view();
  return first_failure(changes_from_wire(w, l, out.changes),
                       handovers_from_wire(w, l, out.handovers));
}

void to_wire(const protocol::Iterate& m, wire::Iterate& out) {
  out.agent(m.agent);
  out.step(m.step);
  out.round(m.round);
  out.degree(m.degree);
  out.neighbours().assign(m.neighbours.begin(), m.neighbours.end());
  out.without().assign(m.without.begin(), m.without.end());
  out.sensing_range(m.sensing_range);
  const std::size_t n = m.cells.size();
  out.cells().resize(n);
  out.x().resize(n);
  out.y().resize(n);
  out.variance().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.cells()[i] = m.cells[i].cell;
    out.x()[i] = m.cells[i].x;
    out.y()[i] = m.cells[i].y;
    out.variance()[i] = m.cells[i].variance;
  }
}

std::string from_wire(const wire::Iterate& w, const Limits& l, protocol::Iterate& out) {
  std::string why = first_failure(check_agent(w.agent(), l), check_step(w.step(), l),
                                  check_cells(w.cells(), l, {&w.x(), &w.y(), &w.variance()}));
  if (!why.empty()) return why;
  if (w.round() < 0 || w.round() >= l.rounds) {
    return "round " + std::to_string(w.round()) + " outside 0.." + std::to_string(l.rounds - 1);
  }
  if (w.step() % std::max(1, l.sense_every) != 0) {
    return "an iterate of step " + std::to_string(w.step()) + ", not a sensing step (every " +
           std::to_string(l.sense_every) + ")";
  }
  if (w.degree() < 0 || w.degree() >= l.agents) return "degree out of range";
  if (w.neighbours().size() != static_cast<std::size_t>(w.degree())) {
    return "a neighbour list of " + std::to_string(w.neighbours().size()) + " for degree " +
           std::to_string(w.degree());
  }
  for (std::size_t i = 0; i < w.neighbours().size(); ++i) {
    if (auto bad = check_agent(w.neighbours()[i], l, "neighbour"); !bad.empty()) return bad;
    if (i > 0 && w.neighbours()[i] <= w.neighbours()[i - 1]) {
      return "neighbour ids not ascending and unique";
    }
  }
  // Members left out: at most every other agent, named once each, never the sender.
  if (w.without().size() >= static_cast<std::size_t>(l.agents)) return "too many left out";
  for (std::size_t i = 0; i < w.without().size(); ++i) {
    if (auto bad = check_agent(w.without()[i], l, "agent left out"); !bad.empty()) return bad;
    if (w.without()[i] == w.agent()) return "the sender leaves itself out";
    if (i > 0 && w.without()[i] <= w.without()[i - 1]) {
      return "ids left out not ascending and unique";
    }
  }
  if (!(w.sensing_range() > 0.0) || !std::isfinite(w.sensing_range())) {
    return "sensing range not positive";
  }
  // One pass over the cells (every round of every step comes through here), with the
  // sender's bounds computed once.
  const bool physical = l.physical();
  double v_min = 0.0, v_max = 0.0;
  if (physical) {
    const double range = l.sensing_range[static_cast<std::size_t>(w.agent())];
    if (w.sensing_range() != range) {
      return fmt_bound("sensing range", w.sensing_range(), range, range, "the scenario's");
    }
    v_min = l.min_variance(w.agent());
    v_max = l.max_variance(w.agent());
  }
  for (std::size_t i = 0; i < w.cells().size(); ++i) {
    const double v = w.variance()[i], y = w.y()[i];
    if (v < 0.0) return "negative variance";
    if (y < 0.0) return "negative confidence";
    if (!physical) continue;
    if (v != 0.0 && !within(v, v_min, v_max)) {  // 0: the sender did not observe the cell
      return fmt_bound("variance", v, v_min, v_max,
                       "the measurement model's bounds for the agent's sensing range");
    }
    if (!within(y, 0.0, l.max_step_confidence)) {
      return fmt_bound("confidence iterate", y, 0.0, l.max_step_confidence,
                       "what one step's consensus can reach");
    }
  }
  out.agent = w.agent();
  out.step = w.step();
  out.round = w.round();
  out.degree = w.degree();
  out.neighbours.assign(w.neighbours().begin(), w.neighbours().end());
  out.without.assign(w.without().begin(), w.without().end());
  out.sensing_range = w.sensing_range();
  out.cells.resize(w.cells().size());
  for (std::size_t i = 0; i < w.cells().size(); ++i) {
    out.cells[i] = {w.cells()[i], w.x()[i], w.y()[i], w.variance()[i]};
  }
  return "";
}

void to_wire(const protocol::LeaderCommand& m, wire::LeaderCommand& out) {
  out.recipient(m.recipient);
  out.step(m.step);
  set(out.q(), m.q);
  set(out.p(), m.p);
  handovers_to_wire(m.handovers, out);
}

std::string from_wire(const wire::LeaderCommand& w, const Limits& l, protocol::LeaderCommand& out) {
  std::string why =
      first_failure(check_agent(w.recipient(), l, "recipient"), check_step(w.step(), l));
  if (!why.empty()) return why;
  if (!finite(w.q()) || !finite(w.p())) return "target not finite";
  out.recipient = w.recipient();
  out.step = w.step();
  out.q = vec(w.q());
  out.p = vec(w.p());
  return handovers_from_wire(w, l, out.handovers);
}

void to_wire(const protocol::RoleAnnouncement& m, wire::RoleAnnouncement& out) {
  out.agent(m.agent);
  out.step(m.step);
  out.join_at(m.join_at);
}

std::string from_wire(const wire::RoleAnnouncement& w, const Limits& l,
                      protocol::RoleAnnouncement& out) {
  std::string why = first_failure(check_agent(w.agent(), l), check_step(w.step(), l));
  if (!why.empty()) return why;
  if (w.join_at() < -1 || w.join_at() >= l.steps) {
    return "join step " + std::to_string(w.join_at()) + " outside -1.." +
           std::to_string(l.steps - 1);
  }
  out = {w.agent(), w.step(), w.join_at()};
  return "";
}

void to_wire(const protocol::LeaderState& m, wire::LeaderState& out) {
  out.step(m.step);
  set(out.q(), m.q);
  set(out.p(), m.p);
  out.informed(m.informed);
  out.progress(m.progress);
}

std::string from_wire(const wire::LeaderState& w, const Limits& l, protocol::LeaderState& out) {
  if (std::string why = check_step(w.step(), l); !why.empty()) return why;
  if (!finite(w.q()) || !finite(w.p()) || !std::isfinite(w.progress())) {
    return "target or progress not finite";
  }
  for (std::size_t i = 0; i < w.informed().size(); ++i) {
    if (std::string why = check_agent(w.informed()[i], l); !why.empty()) return why;
    if (i > 0 && w.informed()[i] <= w.informed()[i - 1]) return "informed ids not ascending";
  }
  out = {w.step(), vec(w.q()), vec(w.p()), w.informed(), w.progress()};
  return "";
}

void to_wire(const protocol::MeasurementReport& m, wire::MeasurementReport& out) {
  out.agent(m.agent);
  out.step(m.step);
  out.cells().clear();
  out.value().clear();
  out.variance().clear();
  for (const auto& c : m.cells) {
    out.cells().push_back(c.cell);
    out.value().push_back(c.value);
    out.variance().push_back(c.variance);
  }
}

std::string from_wire(const wire::MeasurementReport& w, const Limits& l,
                      protocol::MeasurementReport& out) {
  std::string why = first_failure(check_agent(w.agent(), l), check_step(w.step(), l),
                                  check_cells(w.cells(), l, {&w.value(), &w.variance()}));
  if (!why.empty()) return why;
  if (w.step() % std::max(1, l.sense_every) != 0) {
    return "a measurement of step " + std::to_string(w.step()) + ", not a sensing step (every " +
           std::to_string(l.sense_every) + ")";
  }
  for (double v : w.variance()) {
    if (!(v > 0.0)) return "variance not positive";
    if (l.physical()) {
      if (auto bad = check_variance(v, w.agent(), l); !bad.empty()) return bad;
    }
  }
  out.agent = w.agent();
  out.step = w.step();
  out.cells.resize(w.cells().size());
  for (std::size_t i = 0; i < w.cells().size(); ++i) {
    out.cells[i] = {w.cells()[i], w.value()[i], w.variance()[i]};
  }
  return "";
}

void to_wire(const protocol::EstimateReport& m, wire::EstimateReport& out) {
  out.agent(m.agent);
  out.step(m.step);
  out.cells().clear();
  out.estimate().clear();
  out.confidence().clear();
  for (const auto& c : m.cells) {
    out.cells().push_back(c.cell);
    out.estimate().push_back(c.estimate);
    out.confidence().push_back(c.confidence);
  }
}

std::string from_wire(const wire::EstimateReport& w, const Limits& l,
                      protocol::EstimateReport& out) {
  std::string why = first_failure(check_agent(w.agent(), l), check_step(w.step(), l),
                                  check_cells(w.cells(), l, {&w.estimate(), &w.confidence()}));
  if (!why.empty()) return why;
  const double most = l.physical() ? l.max_confidence(w.step()) : 0.0;
  for (double c : w.confidence()) {
    if (!(c > 0.0)) return "confidence not positive";
    if (l.physical() && !within(c, 0.0, most)) {
      return fmt_bound("confidence", c, 0.0, most, "what the sensing steps so far can give");
    }
  }
  out.agent = w.agent();
  out.step = w.step();
  out.cells.resize(w.cells().size());
  for (std::size_t i = 0; i < w.cells().size(); ++i) {
    out.cells[i] = {w.cells()[i], w.estimate()[i], w.confidence()[i]};
  }
  return "";
}

void to_wire(const std::vector<protocol::Pose>& track, wire::PoseTrack& out) {
  out.agent(track.front().agent);
  out.first_step(track.front().step);
  const std::size_t n = track.size();
  for (auto* v : {&out.x(), &out.y(), &out.vx(), &out.vy()}) v->resize(n);
  out.informed().resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.x()[i] = track[i].q.x();
    out.y()[i] = track[i].q.y();
    out.vx()[i] = track[i].p.x();
    out.vy()[i] = track[i].p.y();
    out.informed()[i] = track[i].informed;
  }
  // The union of the poses' changes and handovers (they repeat from pose to pose).
  std::vector<protocol::ViewChange> all;
  std::vector<protocol::Handover> handovers;
  for (const auto& p : track) {
    all.insert(all.end(), p.changes.begin(), p.changes.end());
    handovers.insert(handovers.end(), p.handovers.begin(), p.handovers.end());
  }
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  changes_to_wire(all, out);
  std::sort(handovers.begin(), handovers.end());
  handovers.erase(std::unique(handovers.begin(), handovers.end()), handovers.end());
  handovers_to_wire(handovers, out);
}

std::string from_wire(const wire::PoseTrack& w, const Limits& l, std::vector<protocol::Pose>& out) {
  const std::size_t n = w.x().size();
  for (const auto* v : {&w.y(), &w.vx(), &w.vy()}) {
    if (v->size() != n) {
      return "sequences of mismatched length (" + std::to_string(n) + " and " +
             std::to_string(v->size()) + " values)";
    }
  }
  if (w.informed().size() != n) {
    return "sequences of mismatched length (" + std::to_string(n) + " poses, " +
           std::to_string(w.informed().size()) + " flags)";
  }
  if (n == 0 || n > static_cast<std::size_t>(l.track_every)) {
    return "a track of " + std::to_string(n) + " poses (1 to " + std::to_string(l.track_every) +
           ")";
  }
  // The last step only once the first is known to be in range (a first step near the
  // largest int64 would overflow).
  std::string why = first_failure(check_agent(w.agent(), l), check_step(w.first_step(), l));
  if (why.empty()) why = check_step(w.first_step() + static_cast<std::int64_t>(n) - 1, l);
  if (!why.empty()) return why;
  for (const auto* v : {&w.x(), &w.y(), &w.vx(), &w.vy()}) {
    for (double d : *v) {
      if (!std::isfinite(d)) return "position or velocity not finite";
    }
  }
  std::vector<protocol::ViewChange> changes;
  if (auto why_changes = changes_from_wire(w, l, changes); !why_changes.empty()) return why_changes;
  std::vector<protocol::Handover> handovers;
  if (auto why_h = handovers_from_wire(w, l, handovers); !why_h.empty()) return why_h;
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& p = out[i];
    p.agent = w.agent();
    p.step = w.first_step() + static_cast<core::Step>(i);
    p.q = {w.x()[i], w.y()[i]};
    p.p = {w.vx()[i], w.vy()[i]};
    p.informed = w.informed()[i];
    p.view.clear();  // tracks carry no views
    p.changes = changes;
    p.handovers = handovers;
  }
  return "";
}

namespace {

// Room for what the count of a sequence cannot tell (alignment), and a margin.
constexpr std::size_t kHeaderBytes = 4 + 64;

std::size_t agents_of(const Limits& l) { return static_cast<std::size_t>(std::max(l.agents, 1)); }
std::size_t cells_of(const Limits& l) { return static_cast<std::size_t>(std::max(l.cells, 1)); }
// The membership changes and handovers a receiver accepts (changes_from_wire and
// handovers_from_wire), filled in.
template <class W>
void largest_changes(const Limits& l, W& w) {
  const std::size_t n = 4 * agents_of(l) + 8;
  w.change_agent().resize(n);
  w.change_join().resize(n);
  w.change_effective().resize(n);
}
template <class W>
void largest_handovers(const Limits& l, W& w) {
  const std::size_t n = 2 * agents_of(l) + 8;
  w.handover_from().resize(n);
  w.handover_to().resize(n);
  w.handover_at().resize(n);
}

}  // namespace

template <>
std::size_t largest_sample_bytes<wire::Pose>(const Limits& l) {
  wire::Pose w;
  w.view().resize((agents_of(l) + 7) / 8);
  largest_changes(l, w);
  largest_handovers(l, w);
  return wire::Pose::getCdrSerializedSize(w) + kHeaderBytes;
}

template <>
std::size_t largest_sample_bytes<wire::PoseTrack>(const Limits& l) {
  wire::PoseTrack w;
  const auto n = static_cast<std::size_t>(std::max(l.track_every, 1));
  for (auto* v : {&w.x(), &w.y(), &w.vx(), &w.vy()}) v->resize(n);
  w.informed().resize(n);
  largest_changes(l, w);
  largest_handovers(l, w);
  return wire::PoseTrack::getCdrSerializedSize(w) + kHeaderBytes;
}

template <>
std::size_t largest_sample_bytes<wire::Iterate>(const Limits& l) {
  wire::Iterate w;
  w.neighbours().resize(agents_of(l));
  w.without().resize(agents_of(l));
  for (auto* v : {&w.x(), &w.y(), &w.variance()}) v->resize(cells_of(l));
  w.cells().resize(cells_of(l));
  return wire::Iterate::getCdrSerializedSize(w) + kHeaderBytes;
}

template <>
std::size_t largest_sample_bytes<wire::LeaderCommand>(const Limits& l) {
  wire::LeaderCommand w;
  largest_handovers(l, w);
  return wire::LeaderCommand::getCdrSerializedSize(w) + kHeaderBytes;
}

template <>
std::size_t largest_sample_bytes<wire::RoleAnnouncement>(const Limits& /*l*/) {
  return wire::RoleAnnouncement::getCdrSerializedSize(wire::RoleAnnouncement()) + kHeaderBytes;
}

template <>
std::size_t largest_sample_bytes<wire::LeaderState>(const Limits& l) {
  wire::LeaderState w;
  w.informed().resize(agents_of(l));
  return wire::LeaderState::getCdrSerializedSize(w) + kHeaderBytes;
}

template <>
std::size_t largest_sample_bytes<wire::MeasurementReport>(const Limits& l) {
  wire::MeasurementReport w;
  w.cells().resize(cells_of(l));
  w.value().resize(cells_of(l));
  w.variance().resize(cells_of(l));
  return wire::MeasurementReport::getCdrSerializedSize(w) + kHeaderBytes;
}

template <>
std::size_t largest_sample_bytes<wire::EstimateReport>(const Limits& l) {
  wire::EstimateReport w;
  w.cells().resize(cells_of(l));
  w.estimate().resize(cells_of(l));
  w.confidence().resize(cells_of(l));
  return wire::EstimateReport::getCdrSerializedSize(w) + kHeaderBytes;
}

template <>
std::size_t largest_sample_bytes<wire::GlobalMap>(const Limits& l) {
  wire::GlobalMap w;
  w.estimate().resize(cells_of(l));
  w.confidence().resize(cells_of(l));
  return wire::GlobalMap::getCdrSerializedSize(w) + kHeaderBytes;
}

template <>
std::size_t largest_sample_bytes<wire::ProcessConfig>(const Limits& /*l*/) {
  wire::ProcessConfig w;
  w.name(std::string(256, 'n'));
  w.scenario(std::string(kMaxScenarioBytes, 's'));
  return wire::ProcessConfig::getCdrSerializedSize(w) + kHeaderBytes;
}

std::uint64_t scenario_hash(const std::string& scenario_yaml) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : scenario_yaml) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string participant_user_data(std::uint32_t protocol, std::uint64_t hash) {
  char text[64];
  std::snprintf(text, sizeof text, "flockmap protocol=%u scenario=%016llx",
                static_cast<unsigned>(protocol), static_cast<unsigned long long>(hash));
  return text;
}

bool parse_participant_user_data(const std::vector<std::uint8_t>& data, std::uint32_t& protocol,
                                 std::uint64_t& hash) {
  const std::string text(data.begin(), data.end());
  unsigned p = 0;
  unsigned long long h = 0;
  int used = 0;
  if (text.size() > 64 ||
      std::sscanf(text.c_str(), "flockmap protocol=%u scenario=%16llx%n", &p, &h, &used) != 2 ||
      static_cast<std::size_t>(used) != text.size()) {
    return false;
  }
  protocol = p;
  hash = h;
  return true;
}

}  // namespace flockmap::dds
