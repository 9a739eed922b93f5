#include <algorithm>
#include <set>
#include <vector>

#include <sstream>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include "lgl/util/json.hpp"
#include "lgl/util/yaml.hpp"

namespace lgl {
namespace {

// Where the parser is: one frame per open object or array, for naming a repeated key by its path.
struct Frame {
  bool array = false;
  std::size_t index = 0;        // array: the element being read
  std::string key;              // object: the member being read
  std::set<std::string> keys;   // object: the keys seen so far
};

// The path through the current elements of the first `n` frames, e.g. "cars[2].v".
std::string path_through(const std::vector<Frame>& frames, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    if (frames[i].array) {
      out += fmt::format("[{}]", frames[i].index);
    } else {
      if (!out.empty()) out += '.';
      out += frames[i].key;
    }
  }
  return out;
}

// The path of member `key` of the innermost (object) frame.
std::string path_of(const std::vector<Frame>& frames, const std::string& key) {
  std::string out = path_through(frames, frames.empty() ? 0 : frames.size() - 1);
  if (!out.empty()) out += '.';
  return out + key;
}

// The path of the value being read (empty at the top level).
std::string current_path(const std::vector<Frame>& frames) { return path_through(frames, frames.size()); }

// `seen`: where the collections already checked start in the text (two collections never start at the same
// place, and an alias is the node it names, with its mark). Without it a self-referencing alias (`a: &x [*x]`)
// would recurse forever and nested aliases would be walked once per reference.
void check_yaml_node(const YAML::Node& node, const std::string& source, const std::string& path,
                     std::set<int>& seen) {
  if (!node.IsSequence() && !node.IsMap()) return;
  if (!seen.insert(node.Mark().pos).second) return;
  if (node.IsSequence()) {
    std::size_t i = 0;
    for (const YAML::Node& item : node) check_yaml_node(item, source, fmt::format("{}[{}]", path, i++), seen);
  } else {
    std::set<std::string> keys;
    for (const auto& kv : node) {
      const YAML::Mark m = kv.first.Mark();
      if (!kv.first.IsScalar())  // `? [a, b] : 1`, `~: 1`, `: 1`: no reader has such keys
        throw InputError(fmt::format(
            "{}:{}:{}: {}", source, m.line + 1, m.column + 1,
            located(path, fmt::format("a key must be a name, got {}",
                                      kv.first.IsNull() ? "null" : kv.first.IsMap() ? "a mapping" : "a sequence"))));
      const std::string& key = kv.first.Scalar();
      const std::string here = key_path(path, key);
      if (!keys.insert(key).second)
        throw InputError(fmt::format("{}:{}:{}: {}: duplicate key", source, m.line + 1, m.column + 1, here));
      check_yaml_node(kv.second, source, here, seen);
    }
  }
}

}  // namespace

nlohmann::json parse_json(std::string_view text, const std::string& source) {
  using Event = nlohmann::json::parse_event_t;
  std::vector<Frame> frames;
  const auto element_done = [&] {
    if (!frames.empty() && frames.back().array) ++frames.back().index;
  };
  const nlohmann::json::parser_callback_t track = [&](int, Event event, nlohmann::json& parsed) {
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        frames.push_back(Frame{event == Event::array_start, 0, {}, {}});
        break;
      case Event::key: {
        Frame& f = frames.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second)
          throw InputError(fmt::format("{}: {}: duplicate key", source, path_of(frames, f.key)));
        break;
      }
      case Event::object_end:
      case Event::array_end:
        frames.pop_back();
        element_done();
        break;
      case Event::value:
        element_done();
        break;
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, track);
  } catch (const nlohmann::json::out_of_range& e) {  // a number too large for a double: the value being read
    // nlohmann's "number overflow parsing '1e400'" names no place (review 32); a syntax error's line and column do
    const std::string at = current_path(frames);
    throw InputError(fmt::format("{}: bad JSON{}: {}", source, at.empty() ? "" : " at " + at, e.what()));
  } catch (const nlohmann::json::exception& e) {  // syntax
    throw InputError(fmt::format("{}: bad JSON: {}", source, e.what()));
  }
}

namespace {

// The 1-based line of the '---' that starts the document whose first node is on 0-based line `node_line`: the
// nearest line above it (or it) that begins with "---" (only comments and blank lines come between).
int document_start_line(std::string_view text, int node_line) {
  int start = node_line + 1;  // if no line above begins with "---"
  std::size_t pos = 0;
  for (int line = 0; line <= node_line; ++line) {
    if (text.substr(pos).starts_with("---")) start = line + 1;
    const std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) break;
    pos = end + 1;
  }
  return start;
}

// Where the documents of a YAML stream start, without building them. Why not YAML::LoadAll: yaml-cpp 0.7's LoadAll
// never returns on a ',' outside a flow collection (it reads null documents from it forever; the config fuzzer
// found it, and `lgl sim --config` hung on a file holding ","), so the caller stops after two.
class DocumentStarts final : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

std::string_view line_of(std::string_view text, int line) {  // 1-based
  std::size_t pos = 0;
  for (int l = 1; l < line && pos != std::string_view::npos; ++l) {
    pos = text.find('\n', pos);
    if (pos != std::string_view::npos) ++pos;
  }
  if (pos == std::string_view::npos) return {};
  return text.substr(pos, text.find('\n', pos) - pos);
}

}  // namespace

YAML::Node parse_yaml(std::string_view text, const std::string& source) {
  YAML::Node root;
  try {
    // A second document is an error: YAML::Load reads the first one and drops the rest without a word.
    std::istringstream in{std::string(text)};
    YAML::Parser parser(in);
    DocumentStarts docs;
    while (docs.starts.size() < 2 && parser.HandleNextDocument(docs)) {
    }
    if (docs.starts.size() > 1) {
      const YAML::Mark& second = docs.starts[1];
      const int line = document_start_line(text, second.line);
      if (!line_of(text, line).starts_with("---")) {  // no '---': a token yaml-cpp cannot place, e.g. a stray ','
        // yaml-cpp's lines and columns need not be ours (it also breaks lines at '\r'): name the token if it is there
        const std::string_view at = line_of(text, second.line + 1);
        const auto column = static_cast<std::size_t>(std::max(second.column, 0));
        const std::string token = column < at.size() ? fmt::format("'{}'", at.substr(column, 1)) : "text";
        throw InputError(fmt::format("{}:{}:{}: bad YAML: unexpected {} (a second document without '---')", source,
                                     second.line + 1, second.column + 1, token));
      }
      throw InputError(fmt::format("{}:{}:1: a second YAML document ('---'); a file holds one", source, line));
    }
    root = YAML::Load(std::string(text));
  } catch (const YAML::DeepRecursion& e) {  // its message is yaml-cpp's "bad file"
    throw InputError(fmt::format("{}:{}:{}: bad YAML: nested too deeply (yaml-cpp's recursion limit)", source,
                                 e.mark.line + 1, e.mark.column + 1));
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}:{}:{}: bad YAML: {}", source, e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  std::set<int> seen;
  check_yaml_node(root, source, "", seen);
  return root;
}

std::string canonical_yaml(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return nlohmann::json(node.Scalar()).dump();  // quoted and escaped
    case YAML::NodeType::Sequence: {
      std::string out = "[";
      for (std::size_t i = 0; i < node.size(); ++i) out += (i ? "," : "") + canonical_yaml(node[i]);
      return out + "]";
    }
    case YAML::NodeType::Map: {
      std::vector<std::pair<std::string, std::string>> entries;
      for (const auto& kv : node) entries.emplace_back(canonical_yaml(kv.first), canonical_yaml(kv.second));
      std::sort(entries.begin(), entries.end());
      std::string out = "{";
      for (std::size_t i = 0; i < entries.size(); ++i) out += (i ? "," : "") + entries[i].first + ":" + entries[i].second;
      return out + "}";
    }
    default:
      return "~";  // null or undefined
  }
}

void throw_yaml_scalar_error(const YAML::Node& node, const std::string& where, const char* what) {
  if (!node.IsScalar()) throw InputError(fmt::format("{}: expected {}", where, what));
  throw InputError(fmt::format("{}: expected {}, got '{}'", where, what, node.Scalar()));
}

}  // namespace lgl
