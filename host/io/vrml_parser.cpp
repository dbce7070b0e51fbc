#include "vrml_parser.hpp"

#include <algorithm>
#include <iterator>
#include <optional>
#include <unordered_map>

#include "vrml_tokens.hpp"

namespace mpuface::io::vrml {

std::uint64_t IndexArray::line_of(std::size_t i) const {
  const auto it = std::upper_bound(lines.begin(), lines.end(), i,
                                   [](std::size_t v, const auto& run) { return v < run.first; });
  return it == lines.begin() ? 0 : std::prev(it)->second;
}

namespace {

std::optional<NodeKind> kind_of(std::string_view type) {
  if (type == "Group" || type == "Anchor" || type == "Collision" || type == "Billboard") {
    return NodeKind::kGroup;
  }
  if (type == "Transform") return NodeKind::kTransform;
  if (type == "Switch") return NodeKind::kSwitch;
  if (type == "Shape") return NodeKind::kShape;
  if (type == "IndexedFaceSet") return NodeKind::kFaceSet;
  if (type == "PointSet") return NodeKind::kPointSet;
  if (type == "Coordinate") return NodeKind::kCoordinate;
  if (type == "Normal") return NodeKind::kNormal;
  if (type == "Color") return NodeKind::kColor;
  return std::nullopt;
}

class Parser {
 public:
  Parser(std::string_view bytes, const std::string& name) : t_(bytes, name), c_(t_.cursor()) {}

  std::vector<NodePtr> parse_file() {
    std::vector<NodePtr> roots;
    while (!c_.at_end()) {
      if (statement()) continue;
      if (NodePtr n = node_value()) roots.push_back(std::move(n));
    }
    return roots;
  }

 private:
  // ROUTE, PROTO and EXTERNPROTO carry no geometry: skipped. Returns false for anything else.
  bool statement() {
    const std::string_view t = c_.peek();
    if (t == "ROUTE") {
      c_.next();
      c_.expect_token("a ROUTE source");
      c_.expect("TO");
      c_.expect_token("a ROUTE destination");
    } else if (t == "PROTO" || t == "EXTERNPROTO") {
      c_.next();
      c_.expect_token("a PROTO name");
      skip_balanced("[");
      if (t == "PROTO") {
        skip_balanced("{");
      } else {
        generic_value();  // the URL list
      }
    } else {
      return false;
    }
    return true;
  }

  // Skips a bracketed block (PROTO interface or body) with an explicit stack, not recursion.
  void skip_balanced(std::string_view open) {
    std::vector<std::pair<char, std::uint64_t>> stack;
    if (c_.peek() != open) c_.expect(open);
    do {
      const std::string_view t = c_.peek();
      if (t.empty()) t_.unterminated(stack.back().first, stack.back().second);
      if (t == "{" || t == "[") {
        stack.emplace_back(t.front(), c_.line());
      } else if (t == "}" || t == "]") {
        if (t.front() != (stack.back().first == '{' ? '}' : ']')) {
          c_.fail("mismatched " + quote(t) + " for '" + stack.back().first + "' opened at line " +
                  std::to_string(stack.back().second));
        }
        stack.pop_back();
      } else if (classify(t) == Tok::kString) {
        t_.skip_string();
        continue;
      }
      c_.next();
    } while (!stack.empty());
  }

  // DEF name Type { ... } | USE name | NULL | Type { ... }. Null for node types of no interest.
  NodePtr node_value() {
    std::string_view t = c_.expect_token("a node");
    if (t == "NULL") return nullptr;
    if (t == "USE") {
      const std::string_view name = c_.expect_token("a name after USE");
      const auto it = defs_.find(name);
      if (it == defs_.end()) c_.fail("USE of undefined name " + quote(name));
      return it->second;
    }
    std::string_view def;
    if (t == "DEF") {
      def = c_.expect_token("a name after DEF");
      if (classify(def) != Tok::kWord) c_.fail("expected a name after DEF, found " + quote(def));
      t = c_.expect_token("a node type after DEF");
    }
    if (classify(t) != Tok::kWord) c_.fail("expected a node, found " + quote(t));
    NodePtr node = node_body(t);
    if (!def.empty()) defs_[def] = node;  // after the body, so that a node cannot USE itself
    return node;
  }

  // Type { field value ... }: the fields of a node of interest are kept, all others checked and
  // dropped. Null for node types of no interest.
  NodePtr node_body(std::string_view type) {
    const std::uint64_t line = c_.line();
    open_body(type);
    const std::shared_ptr<Node> node = new_node(type, line);
    for (;;) {
      const std::string_view t = c_.peek();
      if (t.empty()) t_.unterminated('{', line);
      if (t == "}") break;
      if (statement()) continue;
      if (classify(t) != Tok::kWord) {
        c_.fail("expected a field name or '}' in " + quote(type) + ", found " + quote(t));
      }
      c_.next();
      field_entry(node.get(), t);
    }
    c_.next();
    --depth_;
    return node;
  }

  // The '{' after the node type; counts the nesting depth.
  void open_body(std::string_view type) {
    if (c_.peek() != "{") {
      const std::string_view got = c_.peek();
      c_.fail("expected '{' after node type " + quote(type) + ", found " +
              (got.empty() ? std::string("end of file") : quote(got)));
    }
    c_.next();
    if (++depth_ > kMaxDepth) {
      c_.fail("nodes nested deeper than " + std::to_string(kMaxDepth) + " levels");
    }
  }

  // A node of one of the types of interest; null for any other type.
  static std::shared_ptr<Node> new_node(std::string_view type, std::uint64_t line) {
    const std::optional<NodeKind> kind = kind_of(type);
    std::shared_ptr<Node> node;
    if (kind) {
      node = std::make_shared<Node>();
      node->kind = *kind;
      node->line = line;
    }
    return node;
  }

  // What follows the field name `f` (already read) in a node body; `node` is null for a node of
  // no interest.
  void field_entry(Node* node, std::string_view f) {
    if (c_.peek() == "IS") {  // a field of a PROTO body
      c_.next();
      c_.expect_token("a field name after IS");
    } else if (f == "eventIn" || f == "eventOut" || f == "field" || f == "exposedField") {
      c_.expect_token("a field type");  // a Script interface declaration
      c_.expect_token("a field name");
      if (f == "field" || f == "exposedField") generic_value();
    } else if (!node || !field(*node, f)) {
      generic_value();
    }
  }

  // The fields the reader interprets; false for any other, which is then skipped.
  bool field(Node& n, std::string_view f) {
    switch (n.kind) {
      case NodeKind::kSwitch:
        return switch_field(n, f);
      case NodeKind::kTransform:
        return transform_field(n, f);
      case NodeKind::kGroup:
        if (f != "children") return false;
        node_list(n);
        return true;
      case NodeKind::kShape:
        if (f != "geometry") return false;
        n.geometry = node_value();
        return true;
      case NodeKind::kFaceSet:
      case NodeKind::kPointSet:
        return geometry_field(n, f);
      case NodeKind::kCoordinate:
        return f == "point" && number_list(n.numbers, "Coordinate point");
      case NodeKind::kNormal:
        return f == "vector" && number_list(n.numbers, "Normal vector");
      case NodeKind::kColor:
        return f == "color" && number_list(n.numbers, "Color color");
    }
    return false;
  }

  bool switch_field(Node& n, std::string_view f) {
    if (f == "whichChoice")
      n.which_choice = t_.read_int32(f);
    else if (f == "choice" || f == "children")
      node_list(n);
    else
      return false;
    return true;
  }

  bool transform_field(Node& n, std::string_view f) {
    const auto numbers = [&](auto& out) {
      for (auto& v : out) v = t_.read_number(f);
    };
    if (f == "translation")
      numbers(n.translation);
    else if (f == "scale")
      numbers(n.scale);
    else if (f == "center")
      numbers(n.center);
    else if (f == "rotation")
      numbers(n.rotation);
    else if (f == "scaleOrientation")
      numbers(n.scale_orientation);
    else if (f == "children")
      node_list(n);
    else
      return false;
    return true;
  }

  // IndexedFaceSet and PointSet: both are read with the same fields.
  bool geometry_field(Node& n, std::string_view f) {
    if (f == "coordIndex")
      index_list(n.coord_index, f);
    else if (f == "normalIndex")
      index_list(n.normal_index, f);
    else if (f == "colorIndex")
      index_list(n.color_index, f);
    else if (f == "ccw")
      n.ccw = t_.read_bool(f);
    else if (f == "normalPerVertex")
      n.normal_per_vertex = t_.read_bool(f);
    else if (f == "colorPerVertex")
      n.color_per_vertex = t_.read_bool(f);
    else if (f == "coord")
      n.coord = node_value();
    else if (f == "normal")
      n.normal = node_value();
    else if (f == "color")
      n.color = node_value();
    else
      return false;
    return true;
  }

  // MFNode: the nodes of interest become children of `n`; ROUTE and PROTO between them skipped.
  void node_list(Node& n) {
    t_.list([&] {
      if (!statement()) {
        if (NodePtr child = node_value()) n.children.push_back(std::move(child));
      }
    });
  }

  // Any value of a field that is not interpreted: checked for structure, nodes parsed for DEF.
  void generic_value() {
    const std::string_view t = c_.peek();
    switch (classify(t)) {
      case Tok::kEnd:
        c_.fail("unexpected end of file, expected a field value");
      case Tok::kPunct:
        if (t != "[") c_.fail("unexpected " + quote(t) + ", expected a field value");
        t_.list([&] {
          const std::string_view item = c_.peek();
          if (classify(item) == Tok::kPunct) c_.fail("unexpected " + quote(item) + " in a list");
          if (classify(item) == Tok::kWord && item != "TRUE" && item != "FALSE") {
            if (!statement()) node_value();
          } else {
            generic_value();  // a single number: the value is in brackets, so no run
          }
        });
        return;
      case Tok::kString:
        t_.skip_string();
        return;
      case Tok::kNumber:
        while (classify(c_.peek()) == Tok::kNumber) c_.next();
        return;
      case Tok::kWord:
        if (t == "TRUE" || t == "FALSE") {
          c_.next();
        } else {
          node_value();
        }
        return;
    }
  }

  // MFVec3f / MFColor: [ x y z, ... ] or a single x y z.
  bool number_list(std::vector<float>& out, const char* what) {
    out.clear();
    if (c_.peek() != "[") {
      for (int i = 0; i < 3; ++i) out.push_back(t_.read_number(what));
      return true;
    }
    t_.list([&] { out.push_back(t_.read_number(what)); });
    if (out.size() % 3 != 0) {
      c_.fail(std::string(what) + " has " + std::to_string(out.size()) +
              " numbers, not a multiple of 3");
    }
    return true;
  }

  void index_list(IndexArray& out, std::string_view what) {
    out = {};
    t_.list([&] {
      if (out.lines.empty() || out.lines.back().second != c_.line()) {
        out.lines.emplace_back(out.values.size(), c_.line());
      }
      out.values.push_back(t_.read_int32(what));
    });
  }

  Tokens t_;
  TextCursor& c_;
  std::unordered_map<std::string_view, NodePtr> defs_;
  int depth_ = 0;
};

}  // namespace

std::vector<NodePtr> parse_vrml(std::string_view bytes, const std::string& name) {
  return Parser(bytes, name).parse_file();
}

}  // namespace mpuface::io::vrml
