#include "lgl/htsl/parser.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <optional>

#include <fmt/format.h>

#include "lgl/htsl/model.hpp"

namespace lgl::htsl {

ParseError::ParseError(std::string src, int ln, int col, std::string msg)
    : lgl::InputError(fmt::format("{}:{}:{}: {}", src, ln, col, msg)),
      source(std::move(src)),
      line(ln),
      column(col),
      message(std::move(msg)) {}

namespace {

// Deeper formulas are rejected, so that every recursive walk (parser, printer, evaluator,
// destructor) stays far from the stack limit. kMaxDepth bounds the AST; kMaxNesting bounds the
// parser's own recursion (parentheses, prefix operators, right-associative chains). The printed
// form of a tree of depth <= kMaxDepth needs at most 3 nesting levels per tree level, so it always
// parses back.
constexpr int kMaxDepth = 100;
constexpr int kMaxNesting = 500;
// Variables of one quantifier: the duplicate check is quadratic in them (80,000 took 7 s), and the evaluator
// and the grounding multiply the domains of all of them, so a few are all a formula can use.
constexpr std::size_t kMaxQuantifiedVariables = 64;

// ---------------------------------------------------------------------------------------------
// Lexer

enum class Tok {
  kIdent, kInt, kLParen, kRParen, kComma, kColon,
  kNot, kAnd, kOr, kImplies, kIff, kEq, kNeq, kLe, kLt, kGe, kGt, kEnd,
};

struct Token {
  Tok kind = Tok::kEnd;
  std::string_view text;
  int value = 0;        // for kInt
  int line = 1;
  int col = 1;
  bool line_start = false;  // first token on its line
};

std::string describe(const Token& t, bool in_entry = false) {
  switch (t.kind) {
    case Tok::kEnd: return in_entry ? "end of entry" : "end of input";
    case Tok::kIdent: return fmt::format("'{}'", t.text);
    case Tok::kInt: return fmt::format("number '{}'", t.text);
    default: return fmt::format("'{}'", t.text);
  }
}

std::string describe_char(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x21 && u < 0x7f) return fmt::format("character '{}'", c);
  return fmt::format("byte 0x{:02x}", u);
}

bool is_ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_ident_char(char c) { return is_ident_start(c) || (c >= '0' && c <= '9'); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

class Lexer {
 public:
  Lexer(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  std::vector<Token> run() {
    std::vector<Token> out;
    int last_line = 0;
    while (true) {
      skip_space();
      if (i_ >= text_.size()) break;
      Token t;
      t.line = line_;
      t.col = col_;
      t.line_start = line_ != last_line;
      last_line = line_;
      const std::size_t start = i_;
      const char c = text_[i_];
      auto punct = [&](Tok kind, std::size_t len) {
        t.kind = kind;
        advance(len);
      };
      if (is_ident_start(c)) {
        while (i_ < text_.size() && is_ident_char(text_[i_])) advance(1);
        t.kind = Tok::kIdent;
      } else if (is_digit(c) || ((c == '-' || c == '+') && i_ + 1 < text_.size() && is_digit(text_[i_ + 1]))) {
        lex_int(t);
      } else if (c == '(') {
        punct(Tok::kLParen, 1);
      } else if (c == ')') {
        punct(Tok::kRParen, 1);
      } else if (c == ',') {
        punct(Tok::kComma, 1);
      } else if (c == ':') {
        punct(Tok::kColon, 1);
      } else if (c == '&') {
        punct(Tok::kAnd, 1);
      } else if (c == '|') {
        punct(Tok::kOr, 1);
      } else if (c == '=') {
        punct(Tok::kEq, 1);
      } else if (c == '!') {
        if (peek(1) == '=') punct(Tok::kNeq, 2);
        else punct(Tok::kNot, 1);
      } else if (c == '-') {
        if (peek(1) != '>') fail(t, "unexpected character '-', expected '->' or a number");
        punct(Tok::kImplies, 2);
      } else if (c == '<') {
        if (peek(1) == '-' && peek(2) == '>') punct(Tok::kIff, 3);
        else if (peek(1) == '=') punct(Tok::kLe, 2);
        else punct(Tok::kLt, 1);
      } else if (c == '>') {
        if (peek(1) == '=') punct(Tok::kGe, 2);
        else punct(Tok::kGt, 1);
      } else {
        fail(t, fmt::format("unexpected {}, expected a formula", describe_char(c)));
      }
      t.text = text_.substr(start, i_ - start);
      out.push_back(t);
    }
    return out;
  }

 private:
  char peek(std::size_t k) const { return i_ + k < text_.size() ? text_[i_ + k] : '\0'; }

  void advance(std::size_t n) {
    for (std::size_t k = 0; k < n && i_ < text_.size(); ++k, ++i_) {
      if (text_[i_] == '\n') {
        ++line_;
        col_ = 1;
      } else {
        ++col_;
      }
    }
  }

  void skip_space() {
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
        advance(1);
      } else if (c == '#') {
        while (i_ < text_.size() && text_[i_] != '\n') advance(1);
      } else {
        break;
      }
    }
  }

  void lex_int(Token& t) {
    const std::size_t start = i_;
    bool negative = false;
    if (text_[i_] == '-' || text_[i_] == '+') {
      negative = text_[i_] == '-';
      advance(1);
    }
    long long magnitude = 0;
    bool too_big = false;
    while (i_ < text_.size() && is_digit(text_[i_])) {
      magnitude = magnitude * 10 + (text_[i_] - '0');
      if (magnitude > static_cast<long long>(INT_MAX)) {
        too_big = true;
        magnitude = INT_MAX;
      }
      advance(1);
    }
    if (too_big)
      fail(t, fmt::format("number '{}' is out of range", text_.substr(start, i_ - start)));
    if (i_ < text_.size() && is_ident_start(text_[i_]))
      fail(t, fmt::format("unexpected {} after number '{}'", describe_char(text_[i_]),
                          text_.substr(start, i_ - start)));
    t.kind = Tok::kInt;
    t.value = static_cast<int>(negative ? -magnitude : magnitude);
  }

  [[noreturn]] void fail(const Token& t, std::string message) const {
    throw ParseError(std::string(source_), t.line, t.col, std::move(message));
  }

  std::string_view text_;
  std::string_view source_;
  std::size_t i_ = 0;
  int line_ = 1;
  int col_ = 1;
};

// Position just after the token before `end`, or 1:1 for none.
Token end_token(const std::vector<Token>& toks, std::size_t end) {
  Token e;
  e.kind = Tok::kEnd;
  if (end > 0) {  // after the last token before `end` (for an empty entry: its ':')
    const Token& last = toks[end - 1];
    e.line = last.line;
    e.col = last.col + static_cast<int>(last.text.size());
  }
  return e;
}

// ---------------------------------------------------------------------------------------------
// Parser

constexpr std::array<std::string_view, 12> kKeywords = {"true", "false", "dist",   "on", "left", "occurs",
                                                        "forall", "exists", "X",  "F",  "G",    "U"};
bool is_keyword(std::string_view s) { return std::find(kKeywords.begin(), kKeywords.end(), s) != kKeywords.end(); }

// Identifiers with a fixed meaning as terms.
std::optional<Term> constant_term(std::string_view s) {
  Term t;
  if (s == kEgo) {
    t.kind = Term::Kind::kCar;
    t.sort = Sort::kCar;
    t.name = std::string(s);
    return t;
  }
  if (s == "leftmost" || s == "rightmost") {
    t.kind = s == "leftmost" ? Term::Kind::kLeftmost : Term::Kind::kRightmost;
    t.sort = Sort::kLane;
    return t;
  }
  if (parse_action(s)) {
    t.kind = Term::Kind::kAction;
    t.sort = Sort::kAction;
    t.name = std::string(s);
    return t;
  }
  return std::nullopt;
}

const char* a_sort(Sort s) {
  switch (s) {
    case Sort::kCar: return "a car";
    case Sort::kLane: return "a lane";
    case Sort::kDist: return "a distance";
    case Sort::kAction: return "an action";
  }
  return "a term";
}

using MutablePtr = std::shared_ptr<Formula>;

struct Node {
  MutablePtr f;
  int depth = 1;
};

class Parser {
 public:
  Parser(const std::vector<Token>& toks, std::size_t begin, std::size_t end, std::string_view source,
         bool in_entry)
      : toks_(toks), pos_(begin), end_(end), end_tok_(end_token(toks, end)), source_(source),
        in_entry_(in_entry) {}

  FormulaPtr run() {
    Node n = parse_iff();
    if (pos_ < end_) fail(cur(), fmt::format("unexpected {}, expected an operator or {}", describe(cur()),
                                             in_entry_ ? "the end of the entry" : "the end of the formula"));
    infer_sorts();
    return n.f;
  }

 private:
  // --- token access
  const Token& cur() const { return pos_ < end_ ? toks_[pos_] : end_tok_; }
  bool at(Tok k) const { return cur().kind == k; }
  bool at_ident(std::string_view s) const { return at(Tok::kIdent) && cur().text == s; }
  const Token& take() {
    const Token& t = cur();
    if (pos_ < end_) ++pos_;
    return t;
  }
  void expect(Tok k, const char* what) {
    if (!at(k)) fail(cur(), fmt::format("unexpected {}, expected {}", describe(cur(), in_entry_), what));
    take();
  }
  [[noreturn]] void fail(const Token& t, const std::string& message) const {
    throw ParseError(std::string(source_), t.line, t.col, message);
  }
  [[noreturn]] void unexpected(const Token& t, const std::string& expected) const {
    fail(t, fmt::format("unexpected {}, expected {}", describe(t, in_entry_), expected));
  }

  struct NestingGuard {
    Parser& p;
    NestingGuard(Parser& parser, const Token& t) : p(parser) {
      if (++p.nesting_ > kMaxNesting)
        p.fail(t, fmt::format("formula nested too deeply (more than {} parentheses or operators)", kMaxNesting));
    }
    ~NestingGuard() { --p.nesting_; }
  };

  Node make(Formula::Op op, std::vector<Node> kids, const Token& at_tok) {
    auto f = std::make_shared<Formula>();
    f->op = op;
    int depth = 0;
    for (Node& k : kids) {
      depth = std::max(depth, k.depth);
      f->children.push_back(k.f);
    }
    if (depth + 1 > kMaxDepth)
      fail(at_tok, fmt::format("formula nested too deeply (more than {} levels)", kMaxDepth));
    return Node{f, depth + 1};
  }

  // --- precedence levels, loose to tight
  Node parse_iff() {
    NestingGuard guard(*this, cur());
    Node left = parse_implies();
    while (at(Tok::kIff)) {
      const Token& op = take();
      Node right = parse_implies();
      left = make(Formula::Op::kIff, {left, right}, op);
    }
    return left;
  }

  Node parse_implies() {
    Node left = parse_or();
    if (!at(Tok::kImplies)) return left;
    const Token& op = take();
    NestingGuard guard(*this, op);
    Node right = parse_implies();  // right-associative
    return make(Formula::Op::kImplies, {left, right}, op);
  }

  Node parse_or() {
    Node left = parse_and();
    while (at(Tok::kOr)) {
      const Token& op = take();
      Node right = parse_and();
      left = make(Formula::Op::kOr, {left, right}, op);
    }
    return left;
  }

  Node parse_and() {
    Node left = parse_until();
    while (at(Tok::kAnd)) {
      const Token& op = take();
      Node right = parse_until();
      left = make(Formula::Op::kAnd, {left, right}, op);
    }
    return left;
  }

  Node parse_until() {
    Node left = parse_unary();
    if (!at_ident("U")) return left;
    const Token& op = take();
    NestingGuard guard(*this, op);
    Node right = parse_until();  // right-associative
    return make(Formula::Op::kUntil, {left, right}, op);
  }

  Node parse_unary() {
    const Token& t = cur();
    std::optional<Formula::Op> op;
    if (t.kind == Tok::kNot) op = Formula::Op::kNot;
    else if (t.kind == Tok::kIdent && t.text == "X") op = Formula::Op::kNext;
    else if (t.kind == Tok::kIdent && t.text == "F") op = Formula::Op::kFinally;
    else if (t.kind == Tok::kIdent && t.text == "G") op = Formula::Op::kGlobally;
    if (op) {
      take();
      NestingGuard guard(*this, t);
      Node child = parse_unary();
      return make(*op, {child}, t);
    }
    if (at_ident("forall") || at_ident("exists")) return parse_quantifier();
    return parse_primary();
  }

  Node parse_quantifier() {
    const Token& q = take();
    auto f = std::make_shared<Formula>();
    f->op = q.text == "forall" ? Formula::Op::kForall : Formula::Op::kExists;
    const std::size_t scope_mark = scope_.size();
    while (true) {
      const Token& v = cur();
      if (v.kind != Tok::kIdent || is_keyword(v.text) || constant_term(v.text))
        unexpected(v, "a variable name");
      take();
      if (scope_.size() - scope_mark >= kMaxQuantifiedVariables)
        fail(v, fmt::format("more than {} variables in one quantifier", kMaxQuantifiedVariables));
      for (std::size_t k = scope_mark; k < scope_.size(); ++k)
        if (vars_[scope_[k]].name == v.text)
          fail(v, fmt::format("variable '{}' is bound twice in one quantifier", v.text));
      const int id = static_cast<int>(vars_.size());
      vars_.push_back(VarInfo{std::string(v.text), v.line, v.col});
      scope_.push_back(id);
      f->vars.push_back(Variable{std::string(v.text), Sort::kCar});
      var_fixups_.push_back(VarFixup{f.get(), f->vars.size() - 1, id});
      if (at(Tok::kComma)) {
        take();
        continue;
      }
      if (at(Tok::kColon)) {
        take();
        break;
      }
      unexpected(cur(), "',' or ':' after a quantified variable");
    }
    NestingGuard guard(*this, q);
    Node body = parse_iff();
    scope_.resize(scope_mark);
    f->children.push_back(body.f);
    if (body.depth + 1 > kMaxDepth)
      fail(q, fmt::format("formula nested too deeply (more than {} levels)", kMaxDepth));
    return Node{f, body.depth + 1};
  }

  Node parse_primary() {
    const Token& t = cur();
    if (t.kind == Tok::kLParen) {
      take();
      Node inner = parse_iff();
      expect(Tok::kRParen, "')'");
      return inner;
    }
    if (t.kind == Tok::kIdent) {
      if (t.text == "true" || t.text == "false") {
        take();
        return make(t.text == "true" ? Formula::Op::kTrue : Formula::Op::kFalse, {}, t);
      }
      if (t.text == "dist") return parse_atom(Formula::Op::kDist, {Sort::kCar, Sort::kCar, Sort::kDist});
      if (t.text == "on") return parse_atom(Formula::Op::kOn, {Sort::kCar, Sort::kLane});
      if (t.text == "left") return parse_atom(Formula::Op::kLeft, {Sort::kLane, Sort::kLane});
      if (t.text == "occurs") return parse_atom(Formula::Op::kOccurs, {Sort::kCar, Sort::kAction});
      if (!is_keyword(t.text)) return parse_comparison();
    } else if (t.kind == Tok::kInt) {
      return parse_comparison();
    }
    unexpected(t, "a formula");
  }

  // --- atoms with sorted argument positions
  Node parse_atom(Formula::Op op, std::vector<Sort> sorts) {
    const Token& name = take();
    expect(Tok::kLParen, fmt::format("'(' after '{}'", name.text).c_str());
    Node n = make(op, {}, name);
    for (std::size_t k = 0; k < sorts.size(); ++k) {
      if (k > 0) expect(Tok::kComma, fmt::format("',' in {}(...)", name.text).c_str());
      n.f->terms.push_back(Term{});
      parse_sorted_term(sorts[k], n.f.get(), k);
    }
    expect(Tok::kRParen, fmt::format("')' closing {}(...)", name.text).c_str());
    return n;
  }

  // Parses a term in a position of a known sort into node->terms[index].
  void parse_sorted_term(Sort sort, Formula* node, std::size_t index) {
    const Token& t = cur();
    Term& term = node->terms[index];
    if (t.kind == Tok::kInt) {
      if (sort == Sort::kLane) {
        if (t.value < 0) fail(t, fmt::format("lane number must be non-negative, got '{}'", t.text));
        term = Term{Term::Kind::kLane, Sort::kLane, "", t.value};
      } else if (sort == Sort::kDist) {
        check_dist_range(t);
        term = Term{Term::Kind::kDist, Sort::kDist, "", t.value};
      } else {
        unexpected(t, a_sort(sort));
      }
      take();
      return;
    }
    if (t.kind != Tok::kIdent) unexpected(t, a_sort(sort));
    if (const std::optional<int> id = lookup(t.text)) {
      term = Term{Term::Kind::kVariable, sort, std::string(t.text), 0};
      constraints_.push_back(Constraint{Constraint::kSort, *id, -1, sort, t.line, t.col});
      term_fixups_.push_back(TermFixup{node, index, *id});
      take();
      return;
    }
    if (is_keyword(t.text)) unexpected(t, a_sort(sort));
    if (std::optional<Term> c = constant_term(t.text)) {
      if (c->sort != sort)
        fail(t, fmt::format("unexpected '{}' ({}), expected {}", t.text, a_sort(c->sort), a_sort(sort)));
      term = *c;
      take();
      return;
    }
    if (sort != Sort::kCar)
      fail(t, fmt::format("unknown identifier '{}' (not a bound variable), expected {}", t.text, a_sort(sort)));
    term = Term{Term::Kind::kCar, Sort::kCar, std::string(t.text), 0};
    take();
  }

  void check_dist_range(const Token& t) const {
    if (t.value < -2 || t.value > 2)
      fail(t, fmt::format("distance constant '{}' is out of range, expected -2..2", t.text));
  }

  // --- comparisons: term (= | != | <= | < | >= | >) term
  struct RawTerm {
    Token tok;
    std::optional<int> var;      // bound variable id
    std::optional<Term> constant;  // car / lane / action constant (not a number)
    bool number = false;
    bool unbound = false;          // an identifier that is neither bound nor a reserved constant
  };

  RawTerm parse_raw_term() {
    const Token& t = cur();
    RawTerm r;
    r.tok = t;
    if (t.kind == Tok::kInt) {
      r.number = true;
    } else if (t.kind == Tok::kIdent && !is_keyword(t.text)) {
      if (std::optional<int> id = lookup(t.text)) r.var = id;
      else if (std::optional<Term> c = constant_term(t.text)) r.constant = c;
      else {
        r.constant = Term{Term::Kind::kCar, Sort::kCar, std::string(t.text), 0};
        r.unbound = true;
      }
    } else {
      unexpected(t, "a term");
    }
    take();
    return r;
  }

  Node parse_comparison() {
    RawTerm lhs = parse_raw_term();
    const Token& op_tok = cur();
    Formula::Op op;
    switch (op_tok.kind) {
      case Tok::kEq: op = Formula::Op::kEq; break;
      case Tok::kNeq: op = Formula::Op::kNeq; break;
      case Tok::kLe: op = Formula::Op::kLe; break;
      case Tok::kLt: op = Formula::Op::kLt; break;
      case Tok::kGe: op = Formula::Op::kGe; break;
      case Tok::kGt: op = Formula::Op::kGt; break;
      default:
        unexpected(op_tok, fmt::format("a comparison ('=', '!=', '<=', '<', '>=', '>') after {}",
                                       describe(lhs.tok)));
    }
    take();
    RawTerm rhs = parse_raw_term();
    Node n = make(op, {}, op_tok);
    n.f->terms.resize(2);
    if (op == Formula::Op::kEq || op == Formula::Op::kNeq) {
      resolve_equality(lhs, rhs, op_tok, n.f.get());
    } else {
      resolve_dist(lhs, n.f.get(), 0, op_tok);
      resolve_dist(rhs, n.f.get(), 1, op_tok);
    }
    return n;
  }

  void resolve_dist(const RawTerm& r, Formula* node, std::size_t index, const Token& op_tok) {
    if (r.number) {
      check_dist_range(r.tok);
      node->terms[index] = Term{Term::Kind::kDist, Sort::kDist, "", r.tok.value};
    } else if (r.var) {
      node->terms[index] = Term{Term::Kind::kVariable, Sort::kDist, std::string(r.tok.text), 0};
      constraints_.push_back(Constraint{Constraint::kSort, *r.var, -1, Sort::kDist, r.tok.line, r.tok.col});
      term_fixups_.push_back(TermFixup{node, index, *r.var});
    } else if (r.unbound) {
      fail(r.tok, fmt::format("unknown identifier '{}' (not a bound variable), expected a distance", r.tok.text));
    } else {
      fail(r.tok, fmt::format("'{}' is {}, but '{}' compares distances", r.tok.text, a_sort(r.constant->sort),
                              op_tok.text));
    }
  }

  // For an error that an unbound identifier caused: it was read as a car id, which the user rarely meant.
  static std::string unbound_note(std::string_view id) {
    return id.empty() ? "" : fmt::format(" ('{}' is not a bound variable, so it is read as a car id)", id);
  }

  void resolve_equality(const RawTerm& a, const RawTerm& b, const Token& op_tok, Formula* node) {
    const RawTerm* side[2] = {&a, &b};
    // The sort fixed by a constant side, if any.
    std::optional<Sort> known;
    std::string_view unbound_id;  // the side that fixed it is an unbound identifier
    for (const RawTerm* r : side)
      if (r->unbound) unbound_id = r->tok.text;
    for (const RawTerm* r : side) {
      if (!r->constant) continue;
      if (known && *known != r->constant->sort)
        fail(op_tok, fmt::format("'{}' compares {} with {}{}", op_tok.text, a_sort(*known), a_sort(r->constant->sort),
                                 unbound_note(unbound_id)));
      known = r->constant->sort;
    }
    if (a.number && b.number)
      fail(op_tok, fmt::format("cannot tell whether '{} {} {}' compares lanes or distances", a.tok.text,
                               op_tok.text, b.tok.text));
    if (known && (a.number || b.number)) {
      if (*known != Sort::kLane)
        fail(op_tok, fmt::format("'{}' compares {} with a number{}", op_tok.text, a_sort(*known), unbound_note(unbound_id)));
    }
    for (std::size_t k = 0; k < 2; ++k) {
      const RawTerm& r = *side[k];
      Term& term = node->terms[k];
      if (r.constant) {
        term = *r.constant;
      } else if (r.var) {
        term = Term{Term::Kind::kVariable, Sort::kCar, std::string(r.tok.text), 0};
        term_fixups_.push_back(TermFixup{node, k, *r.var});
        if (known)
          constraints_.push_back(Constraint{Constraint::kSort, *r.var, -1, *known, r.tok.line, r.tok.col, unbound_id});
      } else {  // a number: lane or distance, decided by the other side
        if (known) {  // only a lane constant can be the other side here
          if (r.tok.value < 0) fail(r.tok, fmt::format("lane number must be non-negative, got '{}'", r.tok.text));
          term = Term{Term::Kind::kLane, Sort::kLane, "", r.tok.value};
        } else {
          numeric_.push_back(NumericFixup{node, k, *side[1 - k]->var, r.tok});
        }
      }
    }
    if (a.var && b.var)
      constraints_.push_back(Constraint{Constraint::kUnify, *a.var, *b.var, Sort::kCar, op_tok.line, op_tok.col});
  }

  std::optional<int> lookup(std::string_view name) const {
    for (auto it = scope_.rbegin(); it != scope_.rend(); ++it)
      if (vars_[*it].name == name) return *it;
    return std::nullopt;
  }

  // --- sort inference (union-find over variable ids, constraints applied in textual order)
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }

  void infer_sorts() {
    const std::size_t n = vars_.size();
    parent_.resize(n);
    for (std::size_t i = 0; i < n; ++i) parent_[i] = static_cast<int>(i);
    struct ClassSort {
      std::optional<Sort> sort;
      int line = 0, col = 0;
      std::string_view unbound_id = {};
    };
    std::vector<ClassSort> cls(n);
    for (const Constraint& c : constraints_) {
      if (c.kind == Constraint::kSort) {
        ClassSort& s = cls[find(c.a)];
        if (!s.sort) {
          s = ClassSort{c.sort, c.line, c.col, c.unbound_id};
        } else if (*s.sort != c.sort) {
          fail_at(c.line, c.col,
                  fmt::format("variable '{}' is used as {} here but as {} at {}:{}{}", vars_[c.a].name, a_sort(c.sort),
                              a_sort(*s.sort), s.line, s.col,
                              unbound_note(c.unbound_id.empty() ? s.unbound_id : c.unbound_id)));
        }
      } else {
        const int ra = find(c.a), rb = find(c.b);
        if (ra == rb) continue;
        ClassSort sa = cls[ra], sb = cls[rb];
        if (sa.sort && sb.sort && *sa.sort != *sb.sort)
          fail_at(c.line, c.col,
                  fmt::format("'=' compares variable '{}' ({} from {}:{}) with variable '{}' ({} from {}:{})",
                              vars_[c.a].name, a_sort(*sa.sort), sa.line, sa.col, vars_[c.b].name, a_sort(*sb.sort),
                              sb.line, sb.col));
        parent_[rb] = ra;
        if (!sa.sort) cls[ra] = sb;
      }
    }
    for (std::size_t i = 0; i < n; ++i)
      if (!cls[find(static_cast<int>(i))].sort)
        fail_at(vars_[i].line, vars_[i].col, fmt::format("variable '{}' has no sort (it is never used as a car, "
                                                         "lane, distance or action)",
                                                         vars_[i].name));
    for (const NumericFixup& nf : numeric_) {
      const Sort s = *cls[find(nf.var)].sort;
      Term& term = nf.node->terms[nf.index];
      if (s == Sort::kLane) {
        if (nf.tok.value < 0)
          fail(nf.tok, fmt::format("lane number must be non-negative, got '{}'", nf.tok.text));
        term = Term{Term::Kind::kLane, Sort::kLane, "", nf.tok.value};
      } else if (s == Sort::kDist) {
        check_dist_range(nf.tok);
        term = Term{Term::Kind::kDist, Sort::kDist, "", nf.tok.value};
      } else {
        fail(nf.tok, fmt::format("number '{}' compared with variable '{}', which is {}", nf.tok.text,
                                 vars_[nf.var].name, a_sort(s)));
      }
    }
    for (const TermFixup& tf : term_fixups_) tf.node->terms[tf.index].sort = *cls[find(tf.var)].sort;
    for (const VarFixup& vf : var_fixups_) vf.node->vars[vf.index].sort = *cls[find(vf.var)].sort;
  }

  [[noreturn]] void fail_at(int line, int col, const std::string& message) const {
    throw ParseError(std::string(source_), line, col, message);
  }

  struct VarInfo {
    std::string name;
    int line, col;
  };
  struct Constraint {
    enum Kind { kSort, kUnify } kind;
    int a, b;
    Sort sort;
    int line, col;
    std::string_view unbound_id = {};  // the sort comes from this identifier, unbound and so read as a car id
  };
  struct TermFixup {
    Formula* node;
    std::size_t index;
    int var;
  };
  struct VarFixup {
    Formula* node;
    std::size_t index;
    int var;
  };
  struct NumericFixup {
    Formula* node;
    std::size_t index;
    int var;
    Token tok;
  };

  const std::vector<Token>& toks_;
  std::size_t pos_;
  std::size_t end_;
  Token end_tok_;
  std::string_view source_;
  bool in_entry_;
  int nesting_ = -1;  // the whole formula's level is 0: the limit counts parentheses and operators
  std::vector<VarInfo> vars_;
  std::vector<int> scope_;  // ids of the variables in scope, innermost last
  std::vector<Constraint> constraints_;
  std::vector<TermFixup> term_fixups_;
  std::vector<VarFixup> var_fixups_;
  std::vector<NumericFixup> numeric_;
  std::vector<int> parent_;
};

bool is_entry_start(const std::vector<Token>& toks, std::size_t i) {
  return i + 1 < toks.size() && toks[i].kind == Tok::kInt && toks[i].line_start && toks[i + 1].kind == Tok::kColon;
}

}  // namespace

FormulaPtr parse_formula(std::string_view text, std::string_view source) {
  const std::vector<Token> toks = Lexer(text, source).run();
  if (toks.empty()) throw ParseError(std::string(source), 1, 1, "no formula: the input is empty or holds only comments");
  return Parser(toks, 0, toks.size(), source, false).run();
}

std::vector<Preference> parse_preferences(std::string_view text, std::string_view source) {
  const std::vector<Token> toks = Lexer(text, source).run();
  std::vector<Preference> out;
  std::size_t i = 0;
  while (i < toks.size()) {
    if (!is_entry_start(toks, i)) {
      const Token& t = toks[i];
      throw ParseError(std::string(source), t.line, t.col,
                       fmt::format("unexpected {}, expected a preference entry '<integer> : formula'", describe(t)));
    }
    const Token& u = toks[i];
    std::size_t end = i + 2;
    while (end < toks.size() && !is_entry_start(toks, end)) ++end;
    if (u.value < -kMaxPreferenceUtility || u.value > kMaxPreferenceUtility)  // sums must not overflow
      throw ParseError(std::string(source), u.line, u.col,
                       fmt::format("utility {} outside -{}..{}", u.value, kMaxPreferenceUtility, kMaxPreferenceUtility));
    Preference p;
    p.utility = u.value;
    p.formula = Parser(toks, i + 2, end, source, true).run();
    p.source = fmt::format("{}:{}", source, u.line);
    out.push_back(std::move(p));
    i = end;
  }
  return out;
}

bool looks_like_preferences(std::string_view text) {
  try {
    const std::vector<Token> toks = Lexer(text, "").run();
    return is_entry_start(toks, 0);
  } catch (const ParseError& e) {
    // A lexical error before the first two tokens decides nothing; fall back to "formula".
    return false;
  }
}

}  // namespace lgl::htsl
