// Small text helpers of the readers: trimming, whitespace splitting, upper
// case and a strict number parse.
#ifndef UNIAT_IO_TEXT_UTIL_H_
#define UNIAT_IO_TEXT_UTIL_H_

#include <string>
#include <vector>

namespace uniat::io {

// `s` without leading and trailing white space.
std::string Trim(const std::string& s);
// The white-space separated tokens of `s`.
std::vector<std::string> Split(const std::string& s);
// `s` in upper case (ASCII).
std::string Upper(std::string s);
// Whether all of `t` is one number (strtod, no trailing characters, no
// overflow); it may be ±inf or nan: callers that need a finite value check.
bool TryNumber(const std::string& t, double* v);

}  // namespace uniat::io

#endif  // UNIAT_IO_TEXT_UTIL_H_
