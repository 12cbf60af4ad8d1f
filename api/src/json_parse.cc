#include "rollout/api/json_parse.h"

#include <utility>
#include <vector>

namespace rollout::api {
namespace {

// Builds the tree from nlohmann's SAX events (its parser keeps its own explicit stack, so the
// parse itself never recurses); returning false stops the parse at once.
class LimitedDomBuilder {
 public:
  LimitedDomBuilder(Json& root, JsonParseError& error, const JsonLimits& limits)
      : root_(root), error_(error), limits_(limits) {}

  bool null() { return Add(Json(nullptr)) != nullptr; }
  bool boolean(bool v) { return Add(Json(v)) != nullptr; }
  bool number_integer(Json::number_integer_t v) { return Add(Json(v)) != nullptr; }
  bool number_unsigned(Json::number_unsigned_t v) { return Add(Json(v)) != nullptr; }
  bool number_float(Json::number_float_t v, const Json::string_t& /*text*/) {
    return Add(Json(v)) != nullptr;
  }
  bool string(Json::string_t& v) { return Add(Json(std::move(v))) != nullptr; }
  bool binary(Json::binary_t& v) { return Add(Json::binary(std::move(v))) != nullptr; }

  bool start_object(std::size_t /*size*/) { return Open(Json::object()); }
  bool start_array(std::size_t /*size*/) { return Open(Json::array()); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }

  bool key(Json::string_t& k) {
    Frame& top = stack_.back();
    if (top.value->contains(k)) {
      error_.kind = JsonParseError::Kind::kDuplicateKey;
      error_.pointer = PointerOf(stack_.size()) + "/" + PointerToken(k);
      error_.message = "duplicate key '" + k + "'";
      return false;
    }
    top.key = std::move(k);
    return true;
  }

  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const nlohmann::detail::exception& ex) {
    error_.kind = JsonParseError::Kind::kSyntax;
    error_.pointer.clear();
    error_.byte = position;
    // nlohmann's text is "[json.exception.parse_error.101] parse error at line 1, column 13:
    // syntax error while parsing value - ..."; the part after the id is the useful sentence.
    std::string what = ex.what();
    if (const auto close = what.find("] "); close != std::string::npos) what.erase(0, close + 2);
    error_.message = std::move(what);
    return false;
  }

 private:
  struct Frame {
    Json* value;
    std::string key;  // objects: the key whose value comes next
  };

  // Places `v` where the parser is (root, array element or object member).
  Json* Add(Json&& v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Frame& top = stack_.back();
    if (top.value->is_array()) {
      top.value->push_back(std::move(v));
      return &top.value->back();
    }
    Json& slot = (*top.value)[top.key];
    slot = std::move(v);
    return &slot;
  }

  bool Open(Json&& container) {
    if (stack_.size() + 1 > limits_.max_depth) {
      error_.kind = JsonParseError::Kind::kTooDeep;
      error_.pointer = PointerOf(stack_.size());
      if (!stack_.empty()) {
        const Frame& top = stack_.back();
        error_.pointer += "/" + (top.value->is_array() ? std::to_string(top.value->size())
                                                       : PointerToken(top.key));
      }
      error_.message = "nesting deeper than " + std::to_string(limits_.max_depth) +
                       " levels of arrays and objects";
      return false;
    }
    Json* placed = Add(std::move(container));
    stack_.push_back({placed, {}});
    return true;
  }

  bool Close() {
    stack_.pop_back();
    return true;
  }

  // The pointer of the container stack_[depth - 1] ("" for the root), bounded by max_depth
  // tokens: in every open container the current member is the last one added.
  std::string PointerOf(std::size_t depth) const {
    std::string out;
    for (std::size_t i = 1; i < depth; ++i) {
      const Frame& parent = stack_[i - 1];
      out += "/" + (parent.value->is_array() ? std::to_string(parent.value->size() - 1)
                                             : PointerToken(parent.key));
    }
    return out;
  }

  Json& root_;
  JsonParseError& error_;
  const JsonLimits& limits_;
  std::vector<Frame> stack_;
};

}  // namespace

std::optional<Json> ParseJson(std::string_view text, JsonParseError& error,
                              const JsonLimits& limits) {
  Json root;
  LimitedDomBuilder builder(root, error, limits);
  bool ok = false;
  try {
    ok = Json::sax_parse(text.begin(), text.end(), &builder, Json::input_format_t::json,
                         /*strict=*/true, /*ignore_comments=*/false);
  } catch (const Json::exception& e) {  // not expected from the SAX path; kept total
    error.kind = JsonParseError::Kind::kSyntax;
    error.message = e.what();
    ok = false;
  }
  if (!ok) return std::nullopt;
  return root;
}

}  // namespace rollout::api
