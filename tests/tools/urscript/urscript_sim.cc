#include "tests/tools/urscript/urscript_sim.h"

#include <cctype>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <Eigen/Geometry>

namespace virep::testing {

namespace {

using geometry::Pose;

// ---- Errors ---------------------------------------------------------------------------------

struct ScriptError : std::runtime_error {
  ScriptError(int line, const std::string& what) : std::runtime_error("line " + std::to_string(line) + ": " + what) {}
};
struct StopAll {};  // Unwinds a thread when the program halts, ends or fails.

// ---- Lexer ----------------------------------------------------------------------------------

enum class Tok { kNum, kStr, kId, kOp, kNewline, kEof };
struct Token {
  Tok kind;
  std::string text;
  double num{0};
  int line{0};
};

std::vector<Token> Lex(const std::string& src) {
  std::vector<Token> out;
  int line = 1;
  size_t i = 0;
  while (i < src.size()) {
    const char c = src[i];
    if (c == '\n') {
      out.push_back({Tok::kNewline, "\n", 0, line++});
      ++i;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
    } else if (c == '#') {
      while (i < src.size() && src[i] != '\n') ++i;
    } else if (std::isdigit(static_cast<unsigned char>(c)) || (c == '.' && i + 1 < src.size() && std::isdigit(static_cast<unsigned char>(src[i + 1])))) {
      size_t used = 0;
      const double v = std::stod(src.substr(i, 40), &used);
      out.push_back({Tok::kNum, src.substr(i, used), v, line});
      i += used;
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t j = i;
      while (j < src.size() && (std::isalnum(static_cast<unsigned char>(src[j])) || src[j] == '_')) ++j;
      out.push_back({Tok::kId, src.substr(i, j - i), 0, line});
      i = j;
    } else if (c == '"') {
      const size_t j = src.find('"', i + 1);
      if (j == std::string::npos || src.find('\n', i) < j) throw ScriptError(line, "unterminated string");
      out.push_back({Tok::kStr, src.substr(i + 1, j - i - 1), 0, line});
      i = j + 1;
    } else {
      static const char* kTwo[] = {"==", "!=", "<=", ">="};
      std::string op(1, c);
      for (const char* two : kTwo) {
        if (src.compare(i, 2, two) == 0) op = two;
      }
      if (std::string("=<>+-*/%()[],:!").find(c) == std::string::npos) {
        throw ScriptError(line, std::string("unexpected character '") + c + "'");
      }
      out.push_back({Tok::kOp, op, 0, line});
      i += op.size();
    }
  }
  out.push_back({Tok::kNewline, "\n", 0, line});
  out.push_back({Tok::kEof, "", 0, line});
  return out;
}

// ---- Syntax tree ----------------------------------------------------------------------------

struct Expr;
using ExprP = std::unique_ptr<Expr>;
struct Expr {
  enum Kind { kNum, kStr, kBool, kName, kList, kPose, kCall, kIndex, kUnary, kBinary, kRun } kind;
  int line{0};
  double num{0};
  std::string text;  // name, string, operator
  std::vector<ExprP> args;
  std::vector<std::pair<std::string, ExprP>> kwargs;
};

struct Stmt;
using Block = std::vector<std::unique_ptr<Stmt>>;
struct Stmt {
  enum Kind { kExpr, kAssign, kIf, kWhile, kReturn, kHalt, kJoin } kind;
  int line{0};
  enum Scope { kAny, kLocal, kGlobal } scope{kAny};
  std::string name;
  ExprP expr;
  std::vector<std::pair<ExprP, Block>> branches;  // if/elif (while: one)
  Block otherwise;
};

struct Func {
  std::string name;
  std::vector<std::string> params;
  Block body;
  bool thread{false};
  int line{0};
};

struct Script {
  std::map<std::string, std::shared_ptr<Func>> funcs;
  std::string main;
};

class Parser {
 public:
  explicit Parser(std::vector<Token> t) : t_(std::move(t)) {}

  Script ParseScript() {
    Script s;
    SkipNewlines();
    while (Peek().kind != Tok::kEof) {
      if (!IsId("def")) throw ScriptError(Peek().line, "expected a def at the top level");
      std::shared_ptr<Func> f = ParseFunc(&s);
      if (s.main.empty()) s.main = f->name;
      SkipNewlines();
    }
    if (s.main.empty()) throw ScriptError(1, "no def to run");
    return s;
  }

 private:
  const Token& Peek(int k = 0) const { return t_[std::min(pos_ + k, t_.size() - 1)]; }
  const Token& Next() { return t_[std::min(pos_++, t_.size() - 1)]; }
  bool IsId(const char* w) const { return Peek().kind == Tok::kId && Peek().text == w; }
  bool IsOp(const char* o) const { return Peek().kind == Tok::kOp && Peek().text == o; }
  void SkipNewlines() {
    while (Peek().kind == Tok::kNewline) ++pos_;
  }
  void Expect(const char* op) {
    if (!IsOp(op)) throw ScriptError(Peek().line, std::string("expected '") + op + "', got '" + Peek().text + "'");
    ++pos_;
  }
  void EndOfLine() {
    if (Peek().kind != Tok::kNewline) throw ScriptError(Peek().line, "unexpected '" + Peek().text + "'");
    SkipNewlines();
  }
  std::string Name() {
    if (Peek().kind != Tok::kId) throw ScriptError(Peek().line, "expected a name, got '" + Peek().text + "'");
    return Next().text;
  }

  // def NAME(a, b): ... end  (thread NAME(): ... end). Nested defs are hoisted into `s`.
  std::shared_ptr<Func> ParseFunc(Script* s) {
    auto f = std::make_shared<Func>();
    f->line = Peek().line;
    f->thread = Next().text == "thread";
    f->name = Name();
    Expect("(");
    while (!IsOp(")")) {
      f->params.push_back(Name());
      if (!IsOp(")")) Expect(",");
    }
    Expect(")");
    Expect(":");
    EndOfLine();
    if (s->funcs.count(f->name)) throw ScriptError(f->line, "'" + f->name + "' is defined twice");
    s->funcs[f->name] = f;
    script_ = s;
    f->body = ParseBlock();
    if (!IsId("end")) throw ScriptError(Peek().line, "expected 'end' of " + f->name);
    ++pos_;
    EndOfLine();
    return f;
  }

  // Statements up to (not including) end / elif / else.
  Block ParseBlock() {
    Block b;
    SkipNewlines();
    while (!IsId("end") && !IsId("elif") && !IsId("else")) {
      if (Peek().kind == Tok::kEof) throw ScriptError(Peek().line, "missing 'end'");
      if (IsId("def") || IsId("thread")) {
        ParseFunc(script_);
        continue;
      }
      b.push_back(ParseStmt());
    }
    return b;
  }

  std::unique_ptr<Stmt> ParseStmt() {
    auto s = std::make_unique<Stmt>();
    s->line = Peek().line;
    if (IsId("if") || IsId("while")) {
      const bool loop = Next().text == "while";
      s->kind = loop ? Stmt::kWhile : Stmt::kIf;
      for (bool more = true; more;) {
        ExprP cond = ParseExpr();
        Expect(":");
        EndOfLine();
        s->branches.emplace_back(std::move(cond), ParseBlock());
        more = !loop && IsId("elif");
        if (more) ++pos_;
      }
      if (!loop && IsId("else")) {
        ++pos_;
        Expect(":");
        EndOfLine();
        s->otherwise = ParseBlock();
      }
      if (!IsId("end")) throw ScriptError(Peek().line, "expected 'end'");
      ++pos_;
    } else if (IsId("return")) {
      ++pos_;
      s->kind = Stmt::kReturn;
      if (Peek().kind != Tok::kNewline) s->expr = ParseExpr();
    } else if (IsId("halt")) {
      ++pos_;
      s->kind = Stmt::kHalt;
    } else if (IsId("join")) {
      ++pos_;
      s->kind = Stmt::kJoin;
      s->name = Name();
    } else if (IsId("local") || IsId("global")) {
      s->scope = Next().text == "local" ? Stmt::kLocal : Stmt::kGlobal;
      s->kind = Stmt::kAssign;
      s->name = Name();
      Expect("=");
      s->expr = ParseExpr();
    } else if (Peek().kind == Tok::kId && Peek(1).kind == Tok::kOp && Peek(1).text == "=") {
      s->kind = Stmt::kAssign;
      s->name = Name();
      Expect("=");
      s->expr = ParseExpr();
    } else {
      s->kind = Stmt::kExpr;
      s->expr = ParseExpr();
    }
    EndOfLine();
    return s;
  }

  ExprP Make(Expr::Kind k, int line) {
    auto e = std::make_unique<Expr>();
    e->kind = k;
    e->line = line;
    return e;
  }
  ExprP Binary(std::string op, ExprP a, ExprP b) {
    ExprP e = Make(Expr::kBinary, a->line);
    e->text = std::move(op);
    e->args.push_back(std::move(a));
    e->args.push_back(std::move(b));
    return e;
  }

  ExprP Unary(const char* op, int line, ExprP operand) {
    ExprP e = Make(Expr::kUnary, line);
    e->text = op;
    e->args.push_back(std::move(operand));
    return e;
  }

  ExprP ParseExpr() { return ParseOr(); }
  ExprP ParseOr() {
    ExprP e = ParseAnd();
    while (IsId("or")) ++pos_, e = Binary("or", std::move(e), ParseAnd());
    return e;
  }
  ExprP ParseAnd() {
    ExprP e = ParseNot();
    while (IsId("and")) ++pos_, e = Binary("and", std::move(e), ParseNot());
    return e;
  }
  ExprP ParseNot() {
    if (IsId("not")) {
      const int line = Next().line;
      return Unary("not", line, ParseNot());
    }
    return ParseCompare();
  }
  ExprP ParseCompare() {
    ExprP e = ParseSum();
    for (const char* op : {"==", "!=", "<", ">", "<=", ">="}) {
      if (IsOp(op)) {
        ++pos_;
        return Binary(op, std::move(e), ParseSum());
      }
    }
    return e;
  }
  ExprP ParseSum() {
    ExprP e = ParseProduct();
    while (IsOp("+") || IsOp("-")) {
      const std::string op = Next().text;
      e = Binary(op, std::move(e), ParseProduct());
    }
    return e;
  }
  ExprP ParseProduct() {
    ExprP e = ParseUnary();
    while (IsOp("*") || IsOp("/") || IsOp("%")) {
      const std::string op = Next().text;
      e = Binary(op, std::move(e), ParseUnary());
    }
    return e;
  }
  ExprP ParseUnary() {
    if (IsOp("-")) {
      const int line = Next().line;
      return Unary("-", line, ParseUnary());
    }
    if (IsId("run")) {
      ExprP e = Make(Expr::kRun, Next().line);
      e->args.push_back(ParsePostfix());
      if (e->args[0]->kind != Expr::kCall) throw ScriptError(e->line, "run needs a thread call");
      return e;
    }
    return ParsePostfix();
  }
  ExprP ParsePostfix() {
    ExprP e = ParsePrimary();
    while (IsOp("[")) {
      ExprP idx = Make(Expr::kIndex, Next().line);
      idx->args.push_back(std::move(e));
      idx->args.push_back(ParseExpr());
      Expect("]");
      e = std::move(idx);
    }
    return e;
  }
  // (a, b, name=c)
  void ParseArgs(Expr* call) {
    Expect("(");
    while (!IsOp(")")) {
      if (Peek().kind == Tok::kId && Peek(1).kind == Tok::kOp && Peek(1).text == "=") {
        const std::string k = Name();
        ++pos_;
        call->kwargs.emplace_back(k, ParseExpr());
      } else {
        if (!call->kwargs.empty()) throw ScriptError(Peek().line, "a positional argument after a named one");
        call->args.push_back(ParseExpr());
      }
      if (!IsOp(")")) Expect(",");
    }
    Expect(")");
  }
  ExprP ParsePrimary() {
    const Token& t = Peek();
    if (t.kind == Tok::kNum) {
      ExprP e = Make(Expr::kNum, t.line);
      e->num = Next().num;
      return e;
    }
    if (t.kind == Tok::kStr) {
      ExprP e = Make(Expr::kStr, t.line);
      e->text = Next().text;
      return e;
    }
    if (IsOp("(")) {
      ++pos_;
      ExprP e = ParseExpr();
      Expect(")");
      return e;
    }
    if (IsOp("[") || (t.kind == Tok::kId && t.text == "p" && Peek(1).kind == Tok::kOp && Peek(1).text == "[")) {
      ExprP e = Make(IsOp("[") ? Expr::kList : Expr::kPose, t.line);
      if (e->kind == Expr::kPose) ++pos_;
      Expect("[");
      while (!IsOp("]")) {
        e->args.push_back(ParseExpr());
        if (!IsOp("]")) Expect(",");
      }
      Expect("]");
      if (e->kind == Expr::kPose && e->args.size() != 6) throw ScriptError(t.line, "a pose has 6 numbers");
      return e;
    }
    if (t.kind == Tok::kId) {
      if (t.text == "True" || t.text == "False") {
        ExprP e = Make(Expr::kBool, t.line);
        e->num = Next().text == "True";
        return e;
      }
      ExprP e = Make(Expr::kName, t.line);
      e->text = Next().text;
      if (IsOp("(")) {
        e->kind = Expr::kCall;
        ParseArgs(e.get());
      }
      return e;
    }
    throw ScriptError(t.line, "unexpected '" + t.text + "'");
  }

  std::vector<Token> t_;
  size_t pos_{0};
  Script* script_{nullptr};
};

// ---- Values ---------------------------------------------------------------------------------

struct Value {
  enum Type { kNone, kNum, kBool, kStr, kList, kPose, kThread } type{kNone};
  double num{0};
  std::string str;
  std::vector<double> list;  // kList, kPose (6)
};

Value Num(double v) { return Value{Value::kNum, v, {}, {}}; }
Value Bool(bool v) { return Value{Value::kBool, v ? 1.0 : 0.0, {}, {}}; }

const char* TypeName(Value::Type t) {
  static const char* kNames[] = {"nothing", "a number", "a boolean", "a string", "a list", "a pose", "a thread"};
  return kNames[t];
}

Pose ToPose(const Value& v) {
  const Eigen::Vector3d r(v.list[3], v.list[4], v.list[5]);
  Pose X = Pose::Identity();
  X.translation() = Eigen::Vector3d(v.list[0], v.list[1], v.list[2]);
  if (r.norm() > 0) X.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  return X;
}

Value FromPose(const Pose& X) {
  const Eigen::AngleAxisd aa(X.linear());
  const Eigen::Vector3d r = aa.axis() * aa.angle();
  return Value{Value::kPose, 0, {}, {X.translation().x(), X.translation().y(), X.translation().z(), r.x(), r.y(), r.z()}};
}

std::string Text(const Value& v) {
  char buf[64];
  switch (v.type) {
    case Value::kStr: return v.str;
    case Value::kNum: std::snprintf(buf, sizeof buf, "%g", v.num); return buf;
    case Value::kBool: return v.num != 0 ? "True" : "False";
    default: return std::string("<") + TypeName(v.type) + ">";
  }
}

// ---- The controller -------------------------------------------------------------------------

class Controller {
 public:
  Controller(const Script& s, exec::SimCell* cell, const UrOptions& o) : s_(s), cell_(cell), o_(o), X_(cell->pose()) {
    ticks_per_cycle_ = std::max(1, static_cast<int>(std::lround(o.cycle / exec::SimCell::kTick)));
  }

  Result<UrRun> Run() {
    Spawn(s_.funcs.at(s_.main), {}, true);
    while (true) {
      for (size_t i = 0; i < threads_.size(); ++i) {
        if (!threads_[i]->done) Turn(static_cast<int>(i));
      }
      if (threads_[0]->done || !error_.empty()) break;
      if (cell_->time() > o_.max_time) {
        run_.timed_out = true;
        break;
      }
      for (int k = 0; k < ticks_per_cycle_; ++k) Advance();
    }
    stop_ = true;  // The program ended: every thread ends with it.
    for (size_t i = 0; i < threads_.size(); ++i) {
      if (!threads_[i]->done) Turn(static_cast<int>(i));
    }
    for (auto& t : threads_) t->th.join();
    run_.time = cell_->time();
    if (!error_.empty()) return Status::InvalidArgument(error_);
    return run_;
  }

 private:
  static constexpr int kController = -1;
  struct Frame {
    std::map<std::string, Value> locals;
  };
  struct Th {
    std::thread th;
    bool done{false};
  };
  enum class Flow { kNext, kReturn };

  // ---- Scheduling: exactly one of the controller and the threads runs at a time.
  void Turn(int id) {
    std::unique_lock<std::mutex> lock(mu_);
    turn_ = id;
    cv_.notify_all();
    cv_.wait(lock, [&] { return turn_ == kController; });
  }
  void Yield(int me) {
    std::unique_lock<std::mutex> lock(mu_);
    turn_ = kController;
    cv_.notify_all();
    cv_.wait(lock, [&] { return turn_ == me; });
    if (stop_) throw StopAll{};
  }
  void Spawn(std::shared_ptr<Func> f, std::vector<Value> args, bool main) {
    const int id = static_cast<int>(threads_.size());
    threads_.push_back(std::make_unique<Th>());
    threads_.back()->th = std::thread([this, f, args = std::move(args), id, main] {
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [&] { return turn_ == id; });
      }
      try {
        if (!stop_) Call(*f, args, id, f->line);
        if (main) run_.completed = true;
      } catch (const StopAll&) {
      } catch (const std::exception& e) {
        error_ = e.what();
        stop_ = true;
      }
      std::unique_lock<std::mutex> lock(mu_);
      threads_[id]->done = true;
      turn_ = kController;
      cv_.notify_all();
    });
  }

  // ---- The arm: one 1 ms physics tick.
  void Advance() {
    const double dt = exec::SimCell::kTick;
    if (mode_ == Mode::kLine) {
      const double to_go = line_length_ - line_s_;
      const double limit = std::sqrt(2.0 * line_a_ * to_go);
      line_speed_ = std::min({line_v_, line_speed_ + line_a_ * dt, std::max(limit, line_a_ * dt)});
      line_s_ = std::min(line_length_, line_s_ + line_speed_ * dt);
      const double u = line_s_ / line_length_;
      X_.translation() = line_from_.translation() + u * (line_to_.translation() - line_from_.translation());
      X_.linear() = Eigen::Quaterniond(line_from_.linear()).slerp(u, Eigen::Quaterniond(line_to_.linear())).toRotationMatrix();
      if (line_s_ >= line_length_) mode_ = Mode::kIdle;
    } else if (mode_ == Mode::kSpeed) {
      // Acceleration-limited: the linear part changes by at most a dt, the angular in proportion.
      const exec::Vec6 d = target_ - vel_;
      const double lin = d.head<3>().norm(), ang = d.tail<3>().norm();
      const double f = lin > 1e-12 ? std::min(1.0, accel_ * dt / lin) : (ang > 1e-12 ? std::min(1.0, accel_ * dt / ang) : 1.0);
      vel_ += f * d;
      X_.translation() += vel_.head<3>() * dt;
      const Eigen::Vector3d w = vel_.tail<3>();
      if (w.norm() > 0) X_.linear() = Eigen::AngleAxisd(w.norm() * dt, w.normalized()).toRotationMatrix() * X_.linear();
    }
    cell_->Tick(X_);
  }

  // ---- Statements and expressions.
  Value Call(const Func& f, const std::vector<Value>& args, int me, int line) {
    if (args.size() != f.params.size()) {
      throw ScriptError(line, f.name + " takes " + std::to_string(f.params.size()) + " arguments, got " + std::to_string(args.size()));
    }
    Frame frame;
    for (size_t i = 0; i < args.size(); ++i) frame.locals[f.params[i]] = args[i];
    ++depth_[me];
    Value result;
    Exec(f.body, &frame, me, &result);
    --depth_[me];
    return result;
  }

  Flow Exec(const Block& b, Frame* fr, int me, Value* result) {
    for (const auto& s : b) {
      if (++statements_ > o_.max_statements) throw ScriptError(s->line, "more than " + std::to_string(o_.max_statements) + " statements");
      switch (s->kind) {
        case Stmt::kExpr: ExecCallStatement(*s, fr, me); break;
        case Stmt::kAssign: Assign(*s, Eval(*s->expr, fr, me), fr); break;
        case Stmt::kIf: {
          bool taken = false;
          for (const auto& [cond, body] : s->branches) {
            if (Truth(Eval(*cond, fr, me), cond->line)) {
              taken = true;
              if (Exec(body, fr, me, result) == Flow::kReturn) return Flow::kReturn;
              break;
            }
          }
          if (!taken && Exec(s->otherwise, fr, me, result) == Flow::kReturn) return Flow::kReturn;
          break;
        }
        case Stmt::kWhile:
          while (Truth(Eval(*s->branches[0].first, fr, me), s->line)) {
            if (Exec(s->branches[0].second, fr, me, result) == Flow::kReturn) return Flow::kReturn;
            if (++statements_ > o_.max_statements) throw ScriptError(s->line, "a loop that never ends");
          }
          break;
        case Stmt::kReturn:
          if (s->expr) *result = Eval(*s->expr, fr, me);
          return Flow::kReturn;
        case Stmt::kHalt:
          run_.halted = true;
          stop_ = true;
          throw StopAll{};
        case Stmt::kJoin: {
          const Value th = Lookup(s->name, fr, s->line);
          if (th.type != Value::kThread) throw ScriptError(s->line, "join needs a thread");
          while (!threads_[static_cast<size_t>(th.num)]->done) Yield(me);
          break;
        }
      }
    }
    return Flow::kNext;
  }

  // A call statement; the main program's calls named "step ..." are the skills (UrStepCall).
  void ExecCallStatement(const Stmt& s, Frame* fr, int me) {
    const Expr& e = *s.expr;
    const bool skill = me == 0 && depth_[me] == 1 && e.kind == Expr::kCall && !e.args.empty() &&
                       e.args[0]->kind == Expr::kStr && e.args[0]->text.rfind("step ", 0) == 0;
    if (!skill) {
      Eval(e, fr, me);
      return;
    }
    // A transfer is one call per waypoint: consecutive calls of one step are one record.
    const bool same = !run_.steps.empty() && run_.steps.back().name == e.args[0]->text;
    if (!same) run_.steps.push_back(UrStepCall{e.args[0]->text, e.text, cell_->time(), 0.0, false, false, ""});
    run_.steps.back().returned = false;
    const size_t k = run_.steps.size() - 1;
    const Value v = Eval(e, fr, me);
    UrStepCall& c = run_.steps[k];
    c.ended = cell_->time();
    c.returned = true;
    c.result = v.type == Value::kBool && v.num != 0;
    c.state = cell_->State();
  }

  void Assign(const Stmt& s, Value v, Frame* fr) {
    if (s.scope == Stmt::kGlobal) {
      globals_[s.name] = std::move(v);
    } else if (s.scope == Stmt::kLocal || fr->locals.count(s.name) || !globals_.count(s.name)) {
      fr->locals[s.name] = std::move(v);
    } else {
      globals_[s.name] = std::move(v);
    }
  }

  Value Lookup(const std::string& name, Frame* fr, int line) {
    if (auto it = fr->locals.find(name); it != fr->locals.end()) return it->second;
    if (auto it = globals_.find(name); it != globals_.end()) return it->second;
    throw ScriptError(line, "unknown name '" + name + "'");
  }

  static bool Truth(const Value& v, int line) {
    if (v.type != Value::kBool) throw ScriptError(line, std::string("a condition must be a boolean, not ") + TypeName(v.type));
    return v.num != 0;
  }
  static double Number(const Value& v, int line) {
    if (v.type != Value::kNum) throw ScriptError(line, std::string("expected a number, not ") + TypeName(v.type));
    return v.num;
  }
  static const std::vector<double>& Numbers(const Value& v, size_t n, int line) {
    if ((v.type != Value::kList && v.type != Value::kPose) || (n > 0 && v.list.size() != n)) {
      throw ScriptError(line, "expected " + (n ? std::to_string(n) + " numbers" : std::string("a list")) + ", not " + TypeName(v.type));
    }
    return v.list;
  }
  static const Value& PoseArg(const Value& v, int line) {
    if (v.type != Value::kPose) throw ScriptError(line, std::string("expected a pose, not ") + TypeName(v.type));
    return v;
  }

  Value Eval(const Expr& e, Frame* fr, int me) {
    switch (e.kind) {
      case Expr::kNum: return Num(e.num);
      case Expr::kBool: return Bool(e.num != 0);
      case Expr::kStr: return Value{Value::kStr, 0, e.text, {}};
      case Expr::kName: return Lookup(e.text, fr, e.line);
      case Expr::kList:
      case Expr::kPose: {
        Value v{e.kind == Expr::kList ? Value::kList : Value::kPose, 0, {}, {}};
        for (const auto& a : e.args) v.list.push_back(Number(Eval(*a, fr, me), a->line));
        return v;
      }
      case Expr::kIndex: {
        const Value v = Eval(*e.args[0], fr, me);
        const double i = Number(Eval(*e.args[1], fr, me), e.line);
        const std::vector<double>& l = Numbers(v, 0, e.line);
        if (i != std::floor(i) || i < 0 || i >= static_cast<double>(l.size())) throw ScriptError(e.line, "index out of range");
        return Num(l[static_cast<size_t>(i)]);
      }
      case Expr::kUnary: {
        const Value v = Eval(*e.args[0], fr, me);
        return e.text == "not" ? Bool(!Truth(v, e.line)) : Num(-Number(v, e.line));
      }
      case Expr::kBinary: return EvalBinary(e, fr, me);
      case Expr::kRun: {
        const Expr& call = *e.args[0];
        auto it = s_.funcs.find(call.text);
        if (it == s_.funcs.end() || !it->second->thread) throw ScriptError(e.line, "'" + call.text + "' is not a thread");
        const int id = static_cast<int>(threads_.size());
        depth_[id] = 0;
        Spawn(it->second, {}, false);
        return Value{Value::kThread, static_cast<double>(id), {}, {}};
      }
      case Expr::kCall: {
        auto it = s_.funcs.find(e.text);
        if (it != s_.funcs.end()) {
          if (it->second->thread) throw ScriptError(e.line, "a thread is started with run");
          if (!e.kwargs.empty()) throw ScriptError(e.line, "named arguments are for builtins");
          std::vector<Value> args;
          for (const auto& a : e.args) args.push_back(Eval(*a, fr, me));
          return Call(*it->second, args, me, e.line);
        }
        return Builtin(e, fr, me);
      }
    }
    return {};
  }

  Value EvalBinary(const Expr& e, Frame* fr, int me) {
    const std::string& op = e.text;
    if (op == "and" || op == "or") {
      const bool a = Truth(Eval(*e.args[0], fr, me), e.line);
      if (op == "and" && !a) return Bool(false);
      if (op == "or" && a) return Bool(true);
      return Bool(Truth(Eval(*e.args[1], fr, me), e.line));
    }
    const Value a = Eval(*e.args[0], fr, me), b = Eval(*e.args[1], fr, me);
    if (op == "==" || op == "!=") {
      bool eq = a.type == b.type && a.num == b.num && a.str == b.str && a.list == b.list;
      return Bool(op == "==" ? eq : !eq);
    }
    const double x = Number(a, e.line), y = Number(b, e.line);
    if (op == "+") return Num(x + y);
    if (op == "-") return Num(x - y);
    if (op == "*") return Num(x * y);
    if (op == "/") {
      if (y == 0) throw ScriptError(e.line, "division by zero");
      return Num(x / y);
    }
    if (op == "%") return Num(std::fmod(x, y));
    if (op == "<") return Bool(x < y);
    if (op == ">") return Bool(x > y);
    if (op == "<=") return Bool(x <= y);
    return Bool(x >= y);
  }

  // ---- Builtins.
  Value Builtin(const Expr& e, Frame* fr, int me) {
    std::vector<Value> a;
    for (const auto& x : e.args) a.push_back(Eval(*x, fr, me));
    std::map<std::string, Value> kw;
    for (const auto& [k, x] : e.kwargs) kw[k] = Eval(*x, fr, me);
    const std::string& f = e.text;
    const int line = e.line;
    auto need = [&](size_t n) {
      if (a.size() != n) throw ScriptError(line, f + " takes " + std::to_string(n) + " arguments, got " + std::to_string(a.size()));
    };
    auto named = [&](const char* k, double fallback) { return kw.count(k) ? Number(kw[k], line) : fallback; };
    for (const auto& [k, v] : kw) {
      const bool known = (f == "movel" && (k == "a" || k == "v")) ||
                         (f == "popup" && (k == "title" || k == "error" || k == "blocking"));
      if (!known) throw ScriptError(line, f + " has no argument '" + k + "'");
    }
    if (f == "pose_trans") return need(2), FromPose(ToPose(PoseArg(a[0], line)) * ToPose(PoseArg(a[1], line)));
    if (f == "pose_inv") return need(1), FromPose(ToPose(PoseArg(a[0], line)).inverse());
    if (f == "get_actual_tcp_pose") return need(0), FromPose(X_);
    if (f == "get_tcp_force") {
      need(0);
      const exec::Vec6 w = cell_->Average();
      const Eigen::Matrix3d R = cell_->pose().linear();
      const Eigen::Vector3d F = R * w.head<3>(), M = R * w.tail<3>();
      return Value{Value::kList, 0, {}, {F.x(), F.y(), F.z(), M.x(), M.y(), M.z()}};
    }
    if (f == "zero_ftsensor") return need(0), cell_->ZeroSensor(), Value{};
    if (f == "point_dist") {
      need(2);
      const auto& p = Numbers(PoseArg(a[0], line), 6, line);
      const auto& q = Numbers(PoseArg(a[1], line), 6, line);
      return Num(std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2])));
    }
    if (f == "norm") {
      need(1);
      if (a[0].type == Value::kNum) return Num(std::abs(a[0].num));
      double s = 0;
      for (double v : Numbers(a[0], 0, line)) s += v * v;
      return Num(std::sqrt(s));
    }
    if (f == "cos") return need(1), Num(std::cos(Number(a[0], line)));
    if (f == "sin") return need(1), Num(std::sin(Number(a[0], line)));
    if (f == "sqrt") return need(1), Num(std::sqrt(Number(a[0], line)));
    if (f == "d2r") return need(1), Num(Number(a[0], line) * M_PI / 180.0);
    if (f == "atan2") return need(2), Num(std::atan2(Number(a[0], line), Number(a[1], line)));
    if (f == "get_steptime") return need(0), Num(o_.cycle);
    if (f == "str_cat") return need(2), Value{Value::kStr, 0, Text(a[0]) + Text(a[1]), {}};
    if (f == "textmsg") {
      if (a.empty() || a.size() > 2) throw ScriptError(line, "textmsg takes 1 or 2 arguments");
      run_.messages.push_back(Text(a[0]) + (a.size() > 1 ? Text(a[1]) : ""));
      return {};
    }
    if (f == "popup") {
      need(1);
      // A blocking popup waits for the operator; here it is recorded and the program goes on.
      run_.messages.push_back("popup: " + Text(a[0]));
      return {};
    }
    if (f == "sync") return need(0), Yield(me), Value{};
    if (f == "sleep") {
      need(1);
      const double t = Number(a[0], line);
      if (!(t >= 0) || !std::isfinite(t)) throw ScriptError(line, "sleep needs a time >= 0");
      for (long i = 0, n = std::lround(t / o_.cycle); i < n; ++i) Yield(me);
      return {};
    }
    if (f == "speedl") {
      need(3);
      const auto& xd = Numbers(a[0], 6, line);
      for (int i = 0; i < 6; ++i) target_[i] = xd[static_cast<size_t>(i)];
      accel_ = Positive(Number(a[1], line), "acceleration", line);
      mode_ = Mode::kSpeed;
      const long cycles = std::max(1L, std::lround(Number(a[2], line) / o_.cycle));
      for (long i = 0; i < cycles; ++i) Yield(me);
      return {};
    }
    if (f == "stopl") {
      need(1);
      target_.setZero();
      accel_ = Positive(Number(a[0], line), "deceleration", line);
      if (mode_ == Mode::kSpeed) {
        while (vel_.norm() > 0) Yield(me);
      }
      mode_ = Mode::kIdle;
      vel_.setZero();
      return {};
    }
    if (f == "movel") {
      need(1);
      line_from_ = X_;
      line_to_ = ToPose(PoseArg(a[0], line));
      const double angle = Eigen::AngleAxisd(line_from_.linear().transpose() * line_to_.linear()).angle();
      // As the executor's transfer: the DLO's far end moves no faster than the tool (0.2 m per rad).
      line_length_ = std::max({(line_to_.translation() - line_from_.translation()).norm(), 0.2 * angle, 1e-6});
      line_a_ = Positive(named("a", 1.2), "acceleration", line);
      line_v_ = Positive(named("v", 0.25), "speed", line);
      line_s_ = line_speed_ = 0.0;
      vel_.setZero();
      mode_ = Mode::kLine;
      while (mode_ == Mode::kLine) Yield(me);
      return {};
    }
    throw ScriptError(line, "unknown function '" + f + "'");
  }

  static double Positive(double v, const char* what, int line) {
    if (!(v > 0) || !std::isfinite(v)) throw ScriptError(line, std::string("the ") + what + " must be positive");
    return v;
  }

  const Script& s_;
  exec::SimCell* cell_;
  UrOptions o_;
  UrRun run_;
  std::map<std::string, Value> globals_;
  std::map<int, int> depth_{{0, 0}};
  long statements_{0};
  // The arm.
  enum class Mode { kIdle, kSpeed, kLine } mode_{Mode::kIdle};
  Pose X_;
  exec::Vec6 vel_{exec::Vec6::Zero()}, target_{exec::Vec6::Zero()};
  double accel_{1.0};
  Pose line_from_{Pose::Identity()}, line_to_{Pose::Identity()};
  double line_length_{1.0}, line_s_{0}, line_speed_{0}, line_a_{1.2}, line_v_{0.25};
  int ticks_per_cycle_{8};
  // Threads.
  std::deque<std::unique_ptr<Th>> threads_;
  std::mutex mu_;
  std::condition_variable cv_;
  int turn_{kController};
  bool stop_{false};
  std::string error_;
};

}  // namespace

Result<UrRun> RunUrscript(const std::string& script, exec::SimCell* cell, const UrOptions& options) {
  Script parsed;
  try {
    parsed = Parser(Lex(script)).ParseScript();
  } catch (const ScriptError& e) {
    return Status::InvalidArgument(e.what());
  }
  return Controller(parsed, cell, options).Run();
}

}  // namespace virep::testing
