// The gmsh MSH file, checked on the rank that reads it before PETSc parses it: PETSc's reader
// raises its errors on that rank alone (the others then wait in its next collective call) and does
// not check node tags, entity tags or counts at all (an element naming a node the file lacks
// crashes it). Here a bad file gets a message naming the file, the place and what is wrong.
#pragma once

#include <string>

namespace lbfe::fem {

struct MshCounts {
  double nodes = 0, elements = 0;  // as the file declares them
};

// "" when `path` is an MSH 2.2 or 4.1 file, ASCII or binary, that PETSc's reader takes whole: the
// sections it reads in its order ($MeshFormat, $PhysicalNames, $Entities for 4.1, $Nodes,
// $Elements), each closed by its $End marker and holding the counts its header declares; every
// node's coordinates three finite numbers and its tag unique; every node and element block of an
// entity that $Entities defines; every element of a type PETSc reads, with as many node tags as
// its type has, each defined in $Nodes; no $Periodic section; some elements in a physical group.
// Else what is wrong, naming the file and the line (ASCII) or the byte offset (binary).
std::string CheckMshFile(const std::string &path, MshCounts *counts);

}  // namespace lbfe::fem
