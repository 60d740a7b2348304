#include "fem/msh_file.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "fem/msh_reader.h"

namespace lbfe::fem {
namespace {

// Nodes of the gmsh element types this code reads (gmsh's numbering, all of them types PETSc's
// reader takes); 0: another type. Index: the type.
int NodesOfType(long long type) {
  // line, triangle, quadrangle, tetrahedron, hexahedron, prism, pyramid, second-order line,
  // second-order triangle, -, second-order tetrahedron, -, -, -, point
  static const int kNodes[] = {0, 2, 3, 4, 4, 8, 6, 5, 3, 6, 0, 10, 0, 0, 0, 1};
  return type >= 0 && type < (long long)(sizeof kNodes / sizeof kNodes[0]) ? kNodes[type] : 0;
}

// What the sections hold that later sections refer to.
struct MshContent {
  bool v41 = false;
  std::set<std::pair<long long, long long>> entities, tagged;  // (dim, tag): all, those in a physical group
  std::vector<long long> nodes;                                // node tags, sorted
  long long physical_elements = 0;                             // elements in a physical group
};

constexpr int kMaxPhysicalTags = 16;  // per entity, as PETSc 3.18's reader holds them

// The end of a section whose records stopped early (ASCII: a section marker where a record was due).
bool EndedEarly(MshReader &r, const char *what, long long declared, long long found) {
  if (!r.AtMarker()) return false;
  return r.Fail(
      "its section header declares " + std::to_string(declared) + " " + what + ", it holds " + std::to_string(found),
      true);
}

bool ExpectLine(MshReader &r, const char *marker) {
  std::string line;
  if (!r.Ok()) return false;
  if (!r.Line(&line)) return r.Truncated();
  if (line != marker) return r.Fail(std::string("expected ") + marker);
  return true;
}

// The next section marker, past $Comments sections; "" at the end of the file.
std::string NextSection(MshReader &r) {
  std::string line;
  while (r.Line(&line)) {
    if (line != "$Comments") return line;
    while (r.Line(&line) && line != "$EndComments") {
    }
  }
  return "";
}

// "dim tag "name"" lines (text in both encodings); PETSc keeps a name of up to 127 characters.
bool CheckPhysicalNames(MshReader &r) {
  long long n, v;
  std::string name;
  if (!r.CountLine(&n, "the number of physical names")) return false;
  for (long long k = 0; k < n; ++k) {
    if (!r.BeginText()) return EndedEarly(r, "physical names", n, k);
    if (!r.Int(&v, "a physical name's dimension") || !r.Int(&v, "a physical name's tag")) return false;
    r.Rest(&name);
    if (name.size() < 2 || name.front() != '"' || name.back() != '"')
      return r.Fail("expected a physical name in double quotes");
    if (name.size() > 129) return r.Fail("a physical name longer than 127 characters");
  }
  return ExpectLine(r, "$EndPhysicalNames");
}

// 4.1 $Entities: per entity its tag, box, physical tags and bounding entities.
bool CheckEntities(MshReader &r, MshContent *c) {
  long long count[4], tag, n, v;
  double x;
  std::vector<long long> tags;
  if (!r.Begin()) return r.Fail("expected the $Entities counts");
  for (long long &k : count)
    if (!r.Size(&k, "the $Entities counts (points, curves, surfaces, volumes)")) return false;
  if (!r.End("the $Entities counts")) return false;
  for (int dim = 0; dim < 4; ++dim) {
    for (long long k = 0; k < count[dim]; ++k) {
      if (!r.Begin())
        return EndedEarly(r, "entities", count[0] + count[1] + count[2] + count[3], (long long)c->entities.size());
      if (!r.Int(&tag, "an entity tag")) return false;
      for (int d = 0; d < (dim == 0 ? 3 : 6); ++d)
        if (!r.Real(&x, "an entity's bounding box is not finite numbers")) return false;
      if (!r.Size(&n, "the number of physical tags of an entity")) return false;
      if (n > kMaxPhysicalTags)
        return r.Fail("entity " + std::to_string(tag) + " has " + std::to_string(n) +
                      " physical tags; PETSc reads at most 16");
      if (!r.Ints((size_t)n, &tags, "a physical tag")) return false;
      if (dim > 0 && (!r.Size(&v, "the number of bounding entities") || !r.Ints((size_t)v, &tags, "a bounding entity")))
        return false;
      if (!r.End("an entity has")) return false;
      c->entities.insert({dim, tag});
      if (n > 0) c->tagged.insert({dim, tag});
    }
  }
  return ExpectLine(r, "$EndEntities");
}

// A 4.1 block header: entity dimension, entity tag, a third int (parametric / element type), count.
bool BlockHeader(MshReader &r, const MshContent &c, const char *what, long long *third, long long *count,
                 bool *tagged) {
  long long dim, tag;
  if (!r.Int(&dim, what) || !r.Int(&tag, what) || !r.Int(third, what) || !r.Size(count, what) || !r.End(what))
    return false;
  if (!c.entities.count({dim, tag}))
    return r.Fail("a block of entity " + std::to_string(tag) + " of dimension " + std::to_string(dim) +
                  ", which the $Entities section does not define");
  *tagged = c.tagged.count({dim, tag}) > 0;
  return true;
}

bool CheckCoordinates(MshReader &r) {
  double x;
  for (int d = 0; d < 3; ++d)
    if (!r.Real(&x, "node coordinates are not three finite numbers")) return false;
  return r.End("three node coordinates");
}

// A 4.1 $Nodes or $Elements header: blocks, count, min and max tag.
bool SectionHeader41(MshReader &r, const char *what, long long *blocks, long long *count, long long *lo,
                     long long *hi) {
  if (!r.Begin()) return r.Fail(std::string("expected ") + what);
  return r.Size(blocks, what) && r.Size(count, what) && r.Size(lo, what) && r.Size(hi, what) && r.End(what);
}

// 4.1 $Nodes: blocks of tags then coordinates, tags within the header's [min, max].
bool CheckNodes41(MshReader &r, MshContent *c, long long *declared) {
  long long blocks, lo, hi, param, n, tag;
  bool tagged;
  if (!SectionHeader41(r, "the $Nodes header (blocks, nodes, min, max tag)", &blocks, declared, &lo, &hi)) return false;
  for (long long b = 0; b < blocks; ++b) {
    if (!r.Begin()) return EndedEarly(r, "nodes", *declared, (long long)c->nodes.size());
    if (!BlockHeader(r, *c, "a node block header (dim, entity, parametric, count)", &param, &n, &tagged)) return false;
    if (param != 0)
      return r.Fail(
          "a node block with parametric coordinates, which PETSc does not read; write the mesh with gmsh "
          "option Mesh.SaveParametric = 0");
    for (long long k = 0; k < n; ++k) {
      if (!r.Begin()) return EndedEarly(r, "nodes", *declared, (long long)c->nodes.size());
      if (!r.Size(&tag, "a node tag") || !r.End("a node tag")) return false;
      if (tag < lo || tag > hi)
        return r.Fail("node tag " + std::to_string(tag) + " outside the range [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "] the $Nodes header declares");
      c->nodes.push_back(tag);
    }
    for (long long k = 0; k < n; ++k) {
      if (!r.Begin()) return EndedEarly(r, "nodes", *declared, (long long)c->nodes.size());
      if (!CheckCoordinates(r)) return false;
    }
  }
  if ((long long)c->nodes.size() != *declared)
    return r.Refuse("its $Nodes header declares " + std::to_string(*declared) + " nodes, its blocks hold " +
                    std::to_string(c->nodes.size()));
  return true;
}

// 2.2 $Nodes: a count line, then "tag x y z" records.
bool CheckNodes22(MshReader &r, MshContent *c, long long *declared) {
  long long tag;
  if (!r.CountLine(declared, "the node count")) return false;
  for (long long k = 0; k < *declared; ++k) {
    if (!r.Begin()) return EndedEarly(r, "nodes", *declared, k);
    if (!r.Int(&tag, "a node tag and its coordinates") || !CheckCoordinates(r)) return false;
    c->nodes.push_back(tag);
  }
  return true;
}

// $EndNodes, and node tags unique (PETSc raises a repeated one on the reading rank alone).
bool CheckNodeTagsUnique(MshReader &r, MshContent *c) {
  if (!ExpectLine(r, "$EndNodes")) return false;
  std::sort(c->nodes.begin(), c->nodes.end());
  const auto twice = std::adjacent_find(c->nodes.begin(), c->nodes.end());
  if (twice != c->nodes.end()) return r.Refuse("node tag " + std::to_string(*twice) + " is defined twice in $Nodes");
  // PETSc's reader maps tags to nodes through an array over the whole span of the tags (8 bytes a
  // tag): a sparse numbering would make it allocate far more than the mesh.
  const long long n = (long long)c->nodes.size(), span = n ? c->nodes.back() - c->nodes.front() + 1 : 0;
  if (span > 64 * n + (1LL << 20))
    return r.Refuse("its " + std::to_string(n) + " node tags span " + std::to_string(span) +
                    " numbers, which PETSc's reader would map whole; renumber the nodes (gmsh: "
                    "gmsh.model.mesh.renumberNodes(), or Mesh > Renumber)");
  return true;
}

// The element type's node count, or a refusal of a type PETSc's reader (or this code) does not take.
bool NodesOf(MshReader &r, long long type, int *nodes) {
  *nodes = NodesOfType(type);
  if (*nodes > 0) return true;
  return r.Fail("gmsh element type " + std::to_string(type) +
                " is not one lbfe reads (points, lines, triangles, quadrangles, tetrahedra, hexahedra, prisms, "
                "pyramids of order 1, lines, triangles, tetrahedra of order 2)");
}

// An element's node tags (the rest of its record), as many as its type has, each defined in $Nodes.
bool CheckElementNodes(MshReader &r, const MshContent &c, long long id, long long type, int expected) {
  const long left = r.WordsLeft();
  if (left >= 0 && left != expected)
    return r.Fail("element " + std::to_string(id) + " of gmsh type " + std::to_string(type) + " has " +
                  std::to_string(left) + " nodes, not " + std::to_string(expected));
  for (int k = 0; k < expected; ++k) {
    long long node;
    if (!(c.v41 ? r.Size(&node, "a node tag of an element") : r.Int(&node, "a node tag of an element"))) return false;
    if (!std::binary_search(c.nodes.begin(), c.nodes.end(), node))
      return r.Fail("element " + std::to_string(id) + " names node " + std::to_string(node) +
                    ", which the $Nodes section does not define");
  }
  return r.End("its type has nodes");
}

// 4.1 $Elements: blocks of one entity and element type, records "tag nodes...".
bool CheckElements41(MshReader &r, MshContent *c, long long *declared) {
  long long blocks, lo, hi, type, n, id, found = 0;
  bool tagged;
  int nodes;
  if (!SectionHeader41(r, "the $Elements header (blocks, elements, min, max tag)", &blocks, declared, &lo, &hi))
    return false;
  for (long long b = 0; b < blocks; ++b) {
    if (!r.Begin()) return EndedEarly(r, "elements", *declared, found);
    if (!BlockHeader(r, *c, "an element block header (dim, entity, type, count)", &type, &n, &tagged) ||
        !NodesOf(r, type, &nodes))
      return false;
    for (long long k = 0; k < n; ++k, ++found) {
      if (!r.Begin()) return EndedEarly(r, "elements", *declared, found);
      if (!r.Size(&id, "an element tag and its node tags") || !CheckElementNodes(r, *c, id, type, nodes)) return false;
    }
    if (tagged) c->physical_elements += n;
  }
  if (found != *declared)
    return r.Refuse("its $Elements header declares " + std::to_string(*declared) + " elements, its blocks hold " +
                    std::to_string(found));
  return true;
}

// One 2.2 element after its type: its tags (the first its physical group, 0 for none) and nodes.
bool CheckElement22(MshReader &r, MshContent *c, long long id, long long type, long long ntags) {
  std::vector<long long> tags;
  int nodes;
  // PETSc reads an element's tags and nodes into a buffer of 1004 ints.
  if (ntags < 0 || ntags > 1000)
    return r.Fail("element " + std::to_string(id) + " has " + std::to_string(ntags) + " tags");
  if (!NodesOf(r, type, &nodes) || !r.Ints((size_t)ntags, &tags, "an element's tags")) return false;
  if (!CheckElementNodes(r, *c, id, type, nodes)) return false;
  if (!tags.empty() && tags[0] != 0) ++c->physical_elements;
  return true;
}

// 2.2 $Elements, ASCII: a count line, then "id type ntags tags... nodes..." records.
bool CheckElements22Ascii(MshReader &r, MshContent *c, long long *declared) {
  long long id, type, ntags;
  if (!r.CountLine(declared, "the element count")) return false;
  for (long long k = 0; k < *declared; ++k) {
    if (!r.Begin()) return EndedEarly(r, "elements", *declared, k);
    static const char *kWhat = "an element tag, type, tag count, tags and nodes";
    if (!r.Int(&id, kWhat) || !r.Int(&type, kWhat) || !r.Int(&ntags, kWhat) || !CheckElement22(r, c, id, type, ntags))
      return false;
  }
  return true;
}

// 2.2 $Elements, binary: a count line, then blocks "type count ntags" of records "id tags... nodes...".
bool CheckElements22Binary(MshReader &r, MshContent *c, long long *declared) {
  long long type, n, ntags, id;
  static const char *kHead = "an element block header (type, count, tag count)";
  if (!r.CountLine(declared, "the element count")) return false;
  for (long long found = 0; found < *declared; found += n) {
    if (!r.Begin() || !r.Int(&type, kHead) || !r.Int(&n, kHead) || !r.Int(&ntags, kHead)) return false;
    if (n < 1 || n > *declared - found)
      return r.Fail("an element block of " + std::to_string(n) + " elements where " +
                    std::to_string(*declared - found) + " remain of the count the section declares");
    for (long long k = 0; k < n; ++k)
      if (!r.Int(&id, "an element tag") || !CheckElement22(r, c, id, type, ntags)) return false;
  }
  return true;
}

// $MeshFormat: "version file-type data-size", and in a binary file the int 1 that tells the byte
// order; then $EndMeshFormat. Sets the reader's encoding.
bool CheckFormat(MshReader &r, MshContent *c) {
  std::string line, version;
  int binary = -1, size = 0;
  if (!r.Line(&line) || line.rfind("$MeshFormat", 0) != 0)
    return r.Refuse("not a gmsh MSH file (first line is not $MeshFormat)");
  if (!r.Line(&line)) return r.Truncated();
  std::istringstream fmt(line);
  fmt >> version >> binary >> size;
  if (version != "2.2" && version != "4.1")
    return r.Refuse("MSH version '" + Printable(version) +
                    "'; PETSc 3.18 reads 2.2 and 4.1 (write with gmsh option Mesh.MshFileVersion = 4.1)");
  c->v41 = version == "4.1";
  if ((binary != 0 && binary != 1) || (c->v41 ? size != 4 && size != 8 : size != 8))
    return r.Fail("expected the file type (0 ASCII, 1 binary) and the data size (8, or 4 in 4.1)");
  if (binary) {
    std::int32_t one;
    if (!r.RawInt(&one)) return false;
    std::int32_t swapped = one;
    auto *b = reinterpret_cast<unsigned char *>(&swapped);
    std::reverse(b, b + sizeof swapped);
    if (one != 1 && swapped != 1)
      return r.Refuse("the binary header's byte-order check is not the integer 1 (a damaged binary file)");
    r.SetBinary(size, one != 1);
  }
  return ExpectLine(r, "$EndMeshFormat");
}

// `section` is `marker`, else what is wrong: the sections PETSc reads come in its order.
bool Expect(MshReader &r, const std::string &section, const char *marker) {
  if (section == marker) return true;
  if (section.empty())
    return r.Refuse(std::string(marker) == "$Entities" ? "has no $Entities section (an MSH 4.1 file needs one)"
                                                       : "has no $Nodes or no $Elements section");
  return r.Fail(std::string("expected ") + marker +
                " here: PETSc reads $MeshFormat, $PhysicalNames, $Entities (4.1), $Nodes, $Elements in this order "
                "(write the file with gmsh)");
}

bool CheckSections(MshReader &r, MshContent *c, MshCounts *counts) {
  long long nodes = 0, elements = 0;
  if (!CheckFormat(r, c)) return false;
  std::string section = NextSection(r);
  if (section == "$PhysicalNames") {
    if (!CheckPhysicalNames(r)) return false;
    section = NextSection(r);
  }
  if (c->v41) {
    if (!Expect(r, section, "$Entities") || !CheckEntities(r, c)) return false;
    section = NextSection(r);
  }
  if (!Expect(r, section, "$Nodes") || !(c->v41 ? CheckNodes41(r, c, &nodes) : CheckNodes22(r, c, &nodes)) ||
      !CheckNodeTagsUnique(r, c))
    return false;
  counts->nodes = (double)nodes;
  if (!Expect(r, NextSection(r), "$Elements")) return false;
  if (!(c->v41       ? CheckElements41(r, c, &elements)
        : r.Binary() ? CheckElements22Binary(r, c, &elements)
                     : CheckElements22Ascii(r, c, &elements)) ||
      !ExpectLine(r, "$EndElements"))
    return false;
  counts->elements = (double)elements;
  // PETSc reads a $Periodic section right after $Elements (-dm_plex_gmsh_periodic, on by default),
  // with node tags this check does not follow; no solid of lbfe is periodic.
  if (NextSection(r) == "$Periodic")
    return r.Refuse(
        "has a $Periodic section; lbfe's solids are not periodic: write the mesh without periodic "
        "boundaries");
  if (c->physical_elements == 0)
    return r.Refuse(
        "no element is in a physical group; lbfe finds the solid and its boundaries by physical group "
        "(gmsh Physical Volume / Physical Surface): tag them, or generate the mesh with python -m "
        "lbfe.meshes");
  return true;
}

}  // namespace

std::string CheckMshFile(const std::string &path, MshCounts *counts) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return "cannot open mesh file '" + path + "' (missing or unreadable); give an existing gmsh .msh file with -mesh";
  MshReader r(in, path);
  MshContent content;
  if (!CheckSections(r, &content, counts)) return r.Error();
  return "";
}

}  // namespace lbfe::fem
