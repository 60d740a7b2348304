#include "fem/msh_reader.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace lbfe::fem {
namespace {

void Swap(void *p, size_t n) {
  auto *b = static_cast<unsigned char *>(p);
  std::reverse(b, b + n);
}

bool Blank(const std::string &s) {
  return s.find_first_not_of(" \t\r") == std::string::npos;
}

}  // namespace

std::string Printable(const std::string &s, size_t max) {
  std::string out = s.substr(0, max);
  for (char &ch : out)
    if (ch < 0x20 || ch > 0x7e) ch = '?';
  return s.size() > max ? out + "..." : out;
}

void MshReader::SetBinary(int size_bytes, bool swap) {
  binary_ = true;
  size_bytes_ = size_bytes;
  swap_ = swap;
}

bool MshReader::Line(std::string *line) {
  while (std::getline(in_, *line)) {
    ++line_;
    if (!line->empty() && line->back() == '\r') line->pop_back();
    if (!Blank(*line)) {
      record_ = *line;
      return true;
    }
  }
  return false;
}

bool MshReader::ReadLineRecord() {
  at_marker_ = false;
  if (!Ok()) return false;
  if (!Line(&record_)) return Truncated();
  if (record_[0] == '$') {
    at_marker_ = true;
    return false;
  }
  std::istringstream s(record_);
  words_.clear();
  for (std::string w; s >> w;) words_.push_back(w);
  next_word_ = 0;
  return true;
}

bool MshReader::Begin() {
  text_ = !binary_;
  at_marker_ = false;
  return binary_ ? Ok() : ReadLineRecord();
}

bool MshReader::BeginText() {
  text_ = true;
  return ReadLineRecord();
}

bool MshReader::CountLine(long long *n, const char *what) {
  if (!BeginText()) return AtMarker() ? Fail(std::string("expected ") + what) : false;
  return Size(n, what) && End(what);
}

bool MshReader::Read(void *to, size_t bytes) {
  if (!Ok()) return false;
  if (!in_.read(static_cast<char *>(to), (std::streamsize)bytes)) return Truncated();
  if (swap_) Swap(to, bytes);
  return true;
}

bool MshReader::Word(std::string *w, const char *what) {
  if (!Ok()) return false;
  if (next_word_ >= words_.size()) return Fail(std::string("expected ") + what);
  *w = words_[next_word_++];
  return true;
}

bool MshReader::WordInteger(long long *v, const char *what) {
  std::string w;
  if (!Word(&w, what)) return false;
  char *end = nullptr;
  errno = 0;
  *v = std::strtoll(w.c_str(), &end, 10);
  if (*end || errno) return Fail(std::string("expected ") + what);
  return true;
}

bool MshReader::Int(long long *v, const char *what) {
  if (text_) {
    if (!WordInteger(v, what)) return false;
    if (*v < INT32_MIN || *v > INT32_MAX) return Fail(std::string("expected ") + what + " (a 32-bit integer)");
    return true;
  }
  std::int32_t i;
  if (!Read(&i, sizeof i)) return false;
  *v = i;
  return true;
}

bool MshReader::Size(long long *v, const char *what) {
  if (text_) {
    if (!WordInteger(v, what)) return false;
  } else if (size_bytes_ == 4) {
    std::uint32_t s;
    if (!Read(&s, sizeof s)) return false;
    *v = s;
  } else {
    std::uint64_t u;
    if (!Read(&u, sizeof u)) return false;
    *v = u > (std::uint64_t)INT64_MAX ? -1 : (long long)u;
  }
  if (*v < 0 || *v > INT64_MAX / 64) return Fail(std::string("expected ") + what + " (a size out of range)");
  return true;
}

bool MshReader::Real(double *v, const char *what) {
  if (!text_) {
    if (!Read(v, sizeof *v)) return false;
  } else {
    std::string w;
    if (!Word(&w, what)) return false;
    char *end = nullptr;
    *v = std::strtod(w.c_str(), &end);
    if (*end) return Fail(what);
  }
  if (!std::isfinite(*v)) return Fail(what);
  return true;
}

bool MshReader::Ints(size_t n, std::vector<long long> *v, const char *what) {
  v->clear();  // grown as read: a corrupt count ends at the end of the file, not in an allocation
  for (size_t k = 0; k < n; ++k) {
    long long i;
    if (!Int(&i, what)) return false;
    v->push_back(i);
  }
  return true;
}

void MshReader::Rest(std::string *rest) {
  rest->clear();
  for (; next_word_ < words_.size(); ++next_word_) *rest += (rest->empty() ? "" : " ") + words_[next_word_];
}

long MshReader::WordsLeft() const {
  return text_ ? (long)(words_.size() - next_word_) : -1;
}

bool MshReader::End(const char *what) {
  if (!Ok()) return false;
  if (text_ && next_word_ < words_.size()) return Fail(std::string("more values than ") + what);
  return true;
}

bool MshReader::RawInt(std::int32_t *v) {
  if (!Ok()) return false;
  if (!in_.read(reinterpret_cast<char *>(v), sizeof *v)) return Truncated();
  return true;
}

bool MshReader::Fail(const std::string &what, bool at_end_too) {
  if (!Ok()) return false;
  if (!in_ || (!at_end_too && in_.peek() == EOF)) return Truncated();
  std::ostringstream s;
  s << "mesh file '" << path_ << "' ";
  if (!text_) {
    s << "(binary) at byte " << (long long)in_.tellg() << ": " << what;
  } else {
    s << "line " << line_ << ": " << what << " ('" << Printable(record_) << "')";
  }
  s << "; fix or regenerate the file";
  error_ = s.str();
  return false;
}

bool MshReader::Refuse(const std::string &what) {
  if (Ok()) error_ = "mesh file '" + path_ + "': " + what + "; fix or regenerate the file";
  return false;
}

bool MshReader::Truncated() {
  if (Ok())
    error_ = "mesh file '" + path_ + "' is truncated (a section is not closed by its $End marker); regenerate it";
  return false;
}

}  // namespace lbfe::fem
