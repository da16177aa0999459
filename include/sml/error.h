// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_ERROR_H
#define SML_ERROR_H

/// \file error.h
/// The exception sml throws for bad input, and the program's exit codes.

#include <filesystem>
#include <stdexcept>
#include <string>

namespace sml {

/// Exit codes of the `sml` program (documented in doc/manual.md).
enum Exit_code : int {
  exit_ok = 0,
  exit_failure = 1,       ///< internal error
  exit_usage = 2,         ///< bad command line
  exit_bad_input = 3,     ///< an input file is missing or malformed
  exit_output_error = 4,  ///< an output could not be written
  exit_out_of_memory = 5  ///< the job would exceed --max-memory
};

/// Bad input: names the file, the line or field, and what was expected.
/// what() reads "<file>:<line>: <message>" (or "<file>: <message>" when line is 0).
class Input_error : public std::runtime_error
{
public:
  Input_error(const std::filesystem::path& file, std::size_t line, const std::string& message)
    : std::runtime_error(format(file, line, message)), m_file(file), m_line(line) {}
  Input_error(const std::filesystem::path& file, const std::string& message)
    : Input_error(file, 0, message) {}

  const std::filesystem::path& file() const { return m_file; }
  std::size_t line() const { return m_line; }

private:
  static std::string format(const std::filesystem::path& file, std::size_t line, const std::string& message)
  {
    std::string s = file.string();
    if (line > 0) s += ":" + std::to_string(line);
    return s + ": " + message;
  }
  std::filesystem::path m_file;
  std::size_t m_line;
};

/// A parameter out of its range, found when the inputs are known (a lattice
/// cell size too small for the scene's extent, ...). parameter() is the name of
/// the field of the options (`cell_size`); the program names its flag
/// (`--cell-size`) and exits 2, as for a range checked when parsing.
class Option_error : public std::invalid_argument
{
public:
  /// what() reads "<parameter>: <message>".
  Option_error(const std::string& parameter, const std::string& message)
    : std::invalid_argument(parameter + ": " + message), m_parameter(parameter), m_message(message) {}
  const std::string& parameter() const { return m_parameter; }
  /// What is wrong, without the parameter's name.
  const std::string& message() const { return m_message; }

private:
  std::string m_parameter, m_message;
};

/// An output could not be written.
class Output_error : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

} // namespace sml

#endif // SML_ERROR_H
