#include "lgl/htsl/printer.hpp"

#include <fmt/format.h>

namespace lgl::htsl {

namespace {

using Op = Formula::Op;

// Binding strength, loose (1) to tight (7); quantifiers print like atoms but swallow everything
// to their right, so they get parentheses whenever something follows them.
int precedence(Op op) {
  switch (op) {
    case Op::kIff: return 1;
    case Op::kImplies: return 2;
    case Op::kOr: return 3;
    case Op::kAnd: return 4;
    case Op::kUntil: return 5;
    case Op::kNot: case Op::kNext: case Op::kFinally: case Op::kGlobally: return 6;
    default: return 7;
  }
}

bool right_assoc(Op op) { return op == Op::kImplies || op == Op::kUntil; }

const char* binary_symbol(Op op) {
  switch (op) {
    case Op::kIff: return "<->";
    case Op::kImplies: return "->";
    case Op::kOr: return "|";
    case Op::kAnd: return "&";
    case Op::kUntil: return "U";
    default: return "?";
  }
}

bool is_comparison(Op op) {
  return op == Op::kEq || op == Op::kNeq || op == Op::kLe || op == Op::kLt || op == Op::kGe || op == Op::kGt;
}

const char* comparison_symbol(Op op) {
  switch (op) {
    case Op::kEq: return "=";
    case Op::kNeq: return "!=";
    case Op::kLe: return "<=";
    case Op::kLt: return "<";
    case Op::kGe: return ">=";
    case Op::kGt: return ">";
    default: return "?";
  }
}

const Formula& child(const Formula& f, std::size_t i) {
  if (i >= f.children.size() || !f.children[i]) throw std::invalid_argument("printer: malformed formula node");
  return *f.children[i];
}

const Term& term(const Formula& f, std::size_t i) {
  if (i >= f.terms.size()) throw std::invalid_argument("printer: atom with too few terms");
  return f.terms[i];
}

// `min_prec`: the weakest operator allowed without parentheses here; `rightmost`: nothing follows
// this text up to the end of the enclosing parenthesis (so a quantifier may stay bare).
void print(const Formula& f, int min_prec, bool rightmost, std::string& out) {
  const bool quantifier = f.op == Op::kForall || f.op == Op::kExists;
  if (precedence(f.op) < min_prec || (quantifier && !rightmost)) {
    out += '(';
    print(f, 0, true, out);
    out += ')';
    return;
  }
  switch (f.op) {
    case Op::kTrue: out += "true"; return;
    case Op::kFalse: out += "false"; return;
    case Op::kDist:
      out += fmt::format("dist({}, {}, {})", to_string(term(f, 0)), to_string(term(f, 1)), to_string(term(f, 2)));
      return;
    case Op::kOn: out += fmt::format("on({}, {})", to_string(term(f, 0)), to_string(term(f, 1))); return;
    case Op::kLeft: out += fmt::format("left({}, {})", to_string(term(f, 0)), to_string(term(f, 1))); return;
    case Op::kOccurs: out += fmt::format("occurs({}, {})", to_string(term(f, 0)), to_string(term(f, 1))); return;
    case Op::kNot: case Op::kNext: case Op::kFinally: case Op::kGlobally: {
      const Formula& c = child(f, 0);
      out += f.op == Op::kNot ? "!" : f.op == Op::kNext ? "X " : f.op == Op::kFinally ? "F " : "G ";
      if (f.op == Op::kNot && is_comparison(c.op)) {  // "!(x = y)" reads better than "!x = y"
        out += '(';
        print(c, 0, true, out);
        out += ')';
      } else {
        print(c, 6, rightmost, out);
      }
      return;
    }
    case Op::kIff: case Op::kImplies: case Op::kOr: case Op::kAnd: case Op::kUntil: {
      const int p = precedence(f.op);
      const bool right = right_assoc(f.op);
      print(child(f, 0), right ? p + 1 : p, false, out);
      out += fmt::format(" {} ", binary_symbol(f.op));
      print(child(f, 1), right ? p : p + 1, rightmost, out);
      return;
    }
    case Op::kForall: case Op::kExists: {
      out += f.op == Op::kForall ? "forall " : "exists ";
      for (std::size_t i = 0; i < f.vars.size(); ++i) {
        if (i > 0) out += ", ";
        out += f.vars[i].name;
      }
      out += ": ";
      print(child(f, 0), 0, true, out);
      return;
    }
    default:
      if (is_comparison(f.op)) {
        out += fmt::format("{} {} {}", to_string(term(f, 0)), comparison_symbol(f.op), to_string(term(f, 1)));
        return;
      }
  }
  throw std::invalid_argument("printer: unknown formula operator");
}

}  // namespace

std::string to_string(const Term& t) {
  switch (t.kind) {
    case Term::Kind::kVariable:
    case Term::Kind::kCar:
    case Term::Kind::kAction: return t.name;
    case Term::Kind::kLane:
    case Term::Kind::kDist: return std::to_string(t.value);
    case Term::Kind::kLeftmost: return "leftmost";
    case Term::Kind::kRightmost: return "rightmost";
  }
  return "?";
}

std::string to_string(const Formula& f) {
  std::string out;
  print(f, 0, true, out);
  return out;
}

std::string to_string(const Preference& p) {
  if (!p.formula) throw std::invalid_argument("printer: preference without a formula");
  return fmt::format("{} : {}", p.utility, to_string(*p.formula));
}

}  // namespace lgl::htsl
