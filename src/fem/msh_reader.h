// The values of a gmsh MSH file, read for the file check (msh_file.cpp) in either of its encodings.
// ASCII: a record is a line and its values are the line's words; binary: the values follow one
// another (ints of 4 bytes, sizes of the header's data size, doubles of 8, in the file's byte
// order), with the section markers and a few counts as text lines between them. The first error
// is kept, with the place (line, or byte offset) where it was found; later reads return false.
#pragma once

#include <cstdint>
#include <istream>
#include <string>
#include <vector>

namespace lbfe::fem {

// `s` for a message: at most `max` characters, bytes other than printable ASCII shown as '?' (a
// damaged file's line must not make the message, and summary.json, invalid UTF-8).
std::string Printable(const std::string &s, size_t max = 60);

class MshReader {
 public:
  MshReader(std::istream &in, const std::string &path) : in_(in), path_(path) {}
  // Binary values from here on: `size_bytes` for a size (4.1 data size), swapped when `swap`.
  void SetBinary(int size_bytes, bool swap);
  bool Binary() const { return binary_; }

  // The next non-empty text line (a section marker, a count); false at the end of the file.
  bool Line(std::string *line);
  // A count written as a text line in both encodings (2.2 $Nodes / $Elements, $PhysicalNames).
  bool CountLine(long long *n, const char *what);

  // Starts a record: ASCII reads its line. False at the end of the file (an error) or, ASCII, when
  // the line is a section marker (AtMarker(), no error: the caller says what ended early).
  bool Begin();
  // Starts a record that is a text line in both encodings ($PhysicalNames, the 2.2 counts).
  bool BeginText();
  bool AtMarker() const { return at_marker_; }
  bool Int(long long *v, const char *what);   // int32 in binary
  bool Size(long long *v, const char *what);  // the data size in binary (4.1), never negative
  bool Real(double *v, const char *what);     // a finite double
  bool Ints(size_t n, std::vector<long long> *v, const char *what);
  // A text record's words not read yet, joined by single spaces (and consumed).
  void Rest(std::string *rest);
  // ASCII: the words of the record not read yet; binary: -1.
  long WordsLeft() const;
  // Ends a record: ASCII, no word may be left over.
  bool End(const char *what);
  // The raw 4 bytes of an int (the binary header's byte-order check).
  bool RawInt(std::int32_t *v);

  // Records the first error: what is wrong here (the line, or the byte offset); a bad last line is
  // taken for a file cut short unless `at_end_too`. Refuse: what is wrong with the file as a whole.
  bool Fail(const std::string &what, bool at_end_too = false);
  bool Refuse(const std::string &what);
  bool Truncated();
  bool Ok() const { return error_.empty(); }
  const std::string &Error() const { return error_; }
  const std::string &Path() const { return path_; }

 private:
  bool Read(void *to, size_t bytes);
  bool Word(std::string *w, const char *what);
  bool ReadLineRecord();
  bool WordInteger(long long *v, const char *what);

  std::istream &in_;
  std::string path_, error_, record_;
  std::vector<std::string> words_;
  size_t next_word_ = 0;
  long line_ = 0;
  bool binary_ = false, swap_ = false, at_marker_ = false, text_ = true;
  int size_bytes_ = 8;
};

}  // namespace lbfe::fem
