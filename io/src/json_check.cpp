// Validation of recipe objects (see wetdem/io/json_check.hpp).
#include "wetdem/io/json_check.hpp"

#include "wetdem/format.hpp"

#include <charconv>
#include <sstream>

namespace wetdem::io {

using nlohmann::json;

std::string fmt(double x) { return shortest(x); }

namespace {

std::string type_name(const json& v) {
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

std::string with_unit(double x, const std::string& unit) {
  return fmt(x) + (unit.empty() || unit == "1" ? "" : " " + unit);
}

void check_range(const std::string& ptr, double x, double lo, double hi, const std::string& unit, bool lo_excl) {
  if (!std::isfinite(x)) throw RecipeError(ptr, "must be a finite number");
  if (lo_excl ? !(x > lo) : !(x >= lo))
    throw RecipeError(ptr, std::string("must be ") + (lo_excl ? "> " : ">= ") + with_unit(lo, unit) + ", got " + fmt(x));
  if (!(x <= hi)) throw RecipeError(ptr, "must be <= " + with_unit(hi, unit) + ", got " + fmt(x));
}

}  // namespace

Section::Section(json& j, std::string pointer) : j_(j), pointer_(std::move(pointer)) {
  if (j_.is_null()) j_ = json::object();
  if (!j_.is_object()) throw RecipeError(pointer_, "must be an object, got " + type_name(j_));
}

double Section::real(const std::string& key, double def, double lo, double hi, const std::string& unit,
                     bool lo_exclusive) {
  known_.insert(key);
  if (!j_.contains(key)) {
    if (std::isnan(def)) throw RecipeError(at(key), "required (" + (unit.empty() ? "a number" : unit) + ")");
    j_[key] = def;
    return def;
  }
  const json& v = j_[key];
  if (!v.is_number()) throw RecipeError(at(key), "must be a number, got " + type_name(v));
  const double x = v.get<double>();
  check_range(at(key), x, lo, hi, unit, lo_exclusive);
  return x;
}

double Section::optional_real(const std::string& key, double lo, double hi, const std::string& unit,
                              bool lo_exclusive) {
  known_.insert(key);
  if (!j_.contains(key)) return NAN;
  return real(key, NAN, lo, hi, unit, lo_exclusive);
}

long long Section::integer(const std::string& key, long long def, long long lo, long long hi) {
  known_.insert(key);
  if (!j_.contains(key)) {
    j_[key] = def;
    return def;
  }
  const json& v = j_[key];
  if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
    throw RecipeError(at(key), "must be an integer, got " + (v.is_number() ? fmt(v.get<double>()) : type_name(v)));
  const double as_double = v.get<double>();  // range first: a cast of a huge value is undefined
  if (v.is_number_unsigned() ? v.get<unsigned long long>() > static_cast<unsigned long long>(hi)
                             : as_double > static_cast<double>(hi))
    throw RecipeError(at(key), "must be <= " + std::to_string(hi) + ", got " + v.dump());
  if (!v.is_number_unsigned() && as_double < static_cast<double>(lo))
    throw RecipeError(at(key), "must be >= " + std::to_string(lo) + ", got " + v.dump());
  const long long x = v.is_number_integer() ? v.get<long long>() : static_cast<long long>(as_double);
  if (x < lo) throw RecipeError(at(key), "must be >= " + std::to_string(lo) + ", got " + std::to_string(x));
  if (x > hi) throw RecipeError(at(key), "must be <= " + std::to_string(hi) + ", got " + std::to_string(x));
  j_[key] = x;
  return x;
}

bool Section::flag(const std::string& key, bool def) {
  known_.insert(key);
  if (!j_.contains(key)) {
    j_[key] = def;
    return def;
  }
  const json& v = j_[key];
  if (!v.is_boolean()) throw RecipeError(at(key), "must be true or false, got " + type_name(v));
  return v.get<bool>();
}

std::string Section::text(const std::string& key, const std::string& def) {
  known_.insert(key);
  if (!j_.contains(key)) {
    j_[key] = def;
    return def;
  }
  const json& v = j_[key];
  if (!v.is_string()) throw RecipeError(at(key), "must be a string, got " + type_name(v));
  return v.get<std::string>();
}

std::string Section::choice(const std::string& key, const std::vector<std::string>& choices) {
  const std::string v = text(key, choices.front());
  for (const auto& c : choices)
    if (c == v) return v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
  throw RecipeError(at(key), "must be one of " + list + ", got \"" + v + "\"");
}

json& Section::object(const std::string& key) {
  known_.insert(key);
  json& v = j_[key];
  if (v.is_null()) v = json::object();
  if (!v.is_object()) throw RecipeError(at(key), "must be an object, got " + type_name(v));
  return v;
}

json* Section::raw(const std::string& key) {
  known_.insert(key);
  return j_.contains(key) ? &j_[key] : nullptr;
}

void Section::done() const {
  for (auto it = j_.begin(); it != j_.end(); ++it) {
    if (known_.count(it.key())) continue;
    std::string list;
    for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
    throw RecipeError(at(it.key()), "unknown key (allowed here: " + list + ")");
  }
}

ParamValues check_params(json& j, const std::string& pointer, const ParamSpec* specs, std::size_t n,
                         const std::vector<std::string>& reserved) {
  Section s(j, pointer);
  for (const auto& r : reserved) s.declare(r);
  std::vector<ParamValue> out;
  for (std::size_t k = 0; k < n; ++k) {
    const ParamSpec& p = specs[k];
    ParamValue v;
    v.name = p.name;
    v.type = p.type;
    switch (p.type) {
      case ParamType::Real:
        v.number = s.real(p.name, p.default_value, p.min, p.max, p.unit, p.min_exclusive);
        break;
      case ParamType::Integer:
        if (std::isnan(p.default_value) && !s.has(p.name)) throw RecipeError(s.at(p.name), "required (an integer)");
        v.number = static_cast<double>(s.integer(p.name, static_cast<long long>(p.default_value),
                                                 static_cast<long long>(std::max(p.min, -9.0e15)),
                                                 static_cast<long long>(std::min(p.max, 9.0e15))));
        break;
      case ParamType::Bool:
        v.number = s.flag(p.name, p.default_value != 0.0) ? 1.0 : 0.0;
        break;
      case ParamType::Choice: {
        std::vector<std::string> choices;
        std::stringstream ss(p.choices);
        std::string item;
        while (std::getline(ss, item, '|')) choices.push_back(item);
        v.text = s.choice(p.name, choices);
        break;
      }
      case ParamType::Text:
        v.text = s.text(p.name, p.choices ? p.choices : "");
        break;
    }
    out.push_back(std::move(v));
  }
  s.done();
  ParamValues values(std::move(out));
  values.pointer = pointer;
  return values;
}

}  // namespace wetdem::io
