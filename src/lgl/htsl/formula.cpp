#include "lgl/htsl/formula.hpp"

#include <algorithm>

namespace lgl::htsl {

const char* to_string(Sort sort) {
  switch (sort) {
    case Sort::kCar: return "car";
    case Sort::kLane: return "lane";
    case Sort::kDist: return "distance";
    case Sort::kAction: return "action";
  }
  return "?";
}

bool equal(const Formula& a, const Formula& b) {
  if (a.op != b.op || a.terms != b.terms || a.vars != b.vars || a.children.size() != b.children.size())
    return false;
  for (std::size_t i = 0; i < a.children.size(); ++i) {
    const Formula* x = a.children[i].get();
    const Formula* y = b.children[i].get();
    if (x == y) continue;
    if (!x || !y || !equal(*x, *y)) return false;
  }
  return true;
}

bool is_state_formula(const Formula& f) {
  switch (f.op) {
    case Formula::Op::kNext:
    case Formula::Op::kFinally:
    case Formula::Op::kGlobally:
    case Formula::Op::kUntil:
    case Formula::Op::kOccurs: return false;  // an action is a step's, not a snapshot's
    default: break;
  }
  for (const FormulaPtr& c : f.children)
    if (c && !is_state_formula(*c)) return false;
  return true;
}

namespace {
void collect_cars(const Formula& f, std::vector<std::string>& out) {
  for (const Term& t : f.terms)
    if (t.kind == Term::Kind::kCar && std::find(out.begin(), out.end(), t.name) == out.end()) out.push_back(t.name);
  for (const FormulaPtr& c : f.children)
    if (c) collect_cars(*c, out);
}
}  // namespace

std::vector<std::string> car_constants(const Formula& f) {
  std::vector<std::string> out;
  collect_cars(f, out);
  return out;
}

}  // namespace lgl::htsl
