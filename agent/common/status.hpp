// One error type for everything that crosses a boundary (file, CLI, DDS sample, checkpoint), with
// a category that decides the exit code (LevelDB's Status is the model). Functions return
// Status (no value) or Result<T> (a value or an Error); exceptions are not used across our APIs,
// and every main maps the Error it ends with through exit_code().
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace tacc {

enum class Code : uint8_t {
  kInvalidArgument,  // a flag, scenario field or request that is wrong as given
  kNotFound,         // a named file, node, program or endpoint that is not there
  kIoError,          // reading or writing a file, starting a process, failed
  kCorruption,       // data that does not parse or fails its checks (file or DDS sample)
  kUnavailable,      // a peer or the middleware that did not answer or went away
  kInterrupted,      // stopped by a signal or by the user
};

// "invalid argument", "not found", "I/O error", "corruption", "unavailable", "interrupted".
const char* to_string(Code code);

// What went wrong and what kind of wrong it is. `message` names the thing
// ("agents[2].speed_mps: must be > 0, got -3").
struct Error {
  Code code = Code::kInvalidArgument;
  std::string message;

  static Error invalid_argument(std::string m) { return {Code::kInvalidArgument, std::move(m)}; }
  static Error not_found(std::string m) { return {Code::kNotFound, std::move(m)}; }
  static Error io_error(std::string m) { return {Code::kIoError, std::move(m)}; }
  static Error corruption(std::string m) { return {Code::kCorruption, std::move(m)}; }
  static Error unavailable(std::string m) { return {Code::kUnavailable, std::move(m)}; }
  static Error interrupted(std::string m) { return {Code::kInterrupted, std::move(m)}; }

  // The same error with "<context>: " in front of the message.
  Error with_context(const std::string& context) const { return {code, context + ": " + message}; }
};

// The exit code of a program that ends with `e`: 2 for bad input (invalid argument, not found,
// corruption), 1 for a failure of the run (I/O, unavailable), 130 for an interruption.
int exit_code(const Error& e);

template <typename T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }

  // Precondition: ok().
  T& value() & { return std::get<T>(v_); }
  const T& value() const& { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  // Precondition: !ok().
  const Error& error() const { return std::get<Error>(v_); }

 private:
  std::variant<T, Error> v_;
};

// Result without a value.
class Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT: implicit by design
  bool ok() const { return !error_; }
  explicit operator bool() const { return ok(); }
  // Precondition: !ok().
  const Error& error() const { return *error_; }
  const std::string& message() const { return ok() ? kNone : error_->message; }

 private:
  static inline const std::string kNone;
  std::optional<Error> error_;
};

// Every main's body runs inside this: it returns body(argc, argv), and an exception that escapes
// the body anyway (std::bad_alloc, a library that throws) ends the program with exit code 1 and
// one line "<tool>: internal error: <what>" on stderr instead of std::terminate's abort.
int guarded_main(const char* tool, int argc, char** argv, int (*body)(int, char**));

}  // namespace tacc
