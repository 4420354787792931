// SPDX-License-Identifier: MIT
// Case files: every key of a disc run with its unit, default and valid range, read from TOML
// (toml++), overridden from the command line, validated once, written back resolved, and turned
// into the SI DiscCase the simulator uses. Rpm, degrees and percent exist only here.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "physics/disc_setup.h"

namespace discsim {

/// Bad user input (a case file, a CLI value): the message names the key or file and the range.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using CaseValue = std::variant<double, long, bool, std::string>;

struct CaseKey {
  const char* name;        ///< "section.key" as in the TOML file
  const char* unit;        ///< "%", "deg", "rpm", "s", "m", "Pa", "" ...
  CaseValue defaultValue;  ///< the study's centre point with its measured parameters
  double lo, hi;           ///< valid range for numbers
  bool loOpen, hiOpen;     ///< exclusive bounds
  const char* description;
};

/// All keys, in file order.
const std::vector<CaseKey>& caseKeys();

/// A resolved set of values, one per key.
class CaseConfig {
 public:
  CaseConfig();  ///< the defaults
  /// Reads a TOML case file over the current values; throws InputError (unknown key with a
  /// "did you mean", wrong type, out of range, unreadable or malformed file).
  void loadFile(const std::filesystem::path& path);
  /// Reads TOML case text over the current values, as loadFile does for a file's contents;
  /// `name` (the file name) prefixes the messages. Throws InputError.
  void loadText(std::string_view text, std::string_view name);
  /// Sets one key from text ("run.speed_rpm", "30"); throws InputError.
  void setFromText(const std::string& key, const std::string& text);
  void set(const std::string& key, const CaseValue& value);

  double number(const std::string& key) const;
  long integer(const std::string& key) const;
  bool flag(const std::string& key) const;
  const std::string& text(const std::string& key) const;

  /// Checks every value and the cross-key rules (the time step against its stability limit
  /// unless run.force_time_step); throws InputError.
  void validate() const;
  /// The resolved case as TOML, with units as comments.
  std::string toToml() const;
  /// The SI case for the simulator (validates first).
  DiscCase toDiscCase() const;
  /// The same value for every key (numbers bit for bit).
  bool operator==(const CaseConfig&) const = default;

 private:
  std::map<std::string, CaseValue> values_;
};

/// Text for --help: every key with unit, default, range and meaning.
std::string caseKeyHelp();
/// Closest key names to `key` (edit distance), for "did you mean".
std::string suggestKey(const std::string& key);

}  // namespace discsim
