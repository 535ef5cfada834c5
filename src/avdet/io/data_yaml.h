// An Ultralytics data.yaml's class names, read as Ultralytics reads them.
//
// Ultralytics loads data.yaml with PyYAML's yaml.safe_load, and PyYAML's
// fast loader is libyaml's parser under PyYAML's composer, constructor and
// resolver. ReadDataYamlNames parses with libyaml (Debian's libyaml-dev)
// and then does what PyYAML does with the events: composes the one
// document (anchors and aliases, a repeated anchor or an unknown alias
// refused, a second document refused), resolves each plain scalar, and an
// untagged or `!`-tagged one, with PyYAML's implicit-type table (YAML 1.1:
// yes/no/on/off are booleans, 010 is 8, 1:30 is 90, ~ is null, dates), and
// builds Python's values. The names are then Ultralytics': `names:` a list
// (entry k names class k) or a map whose keys Python's int() turns into
// 0..n-1 (a later equal key replaces an earlier one, as in a Python dict),
// each name Python's str() of its value (1.50 is "1.5", yes is "True"), and
// `nc:` where given equal to the count.
//
// Refused, with the file, the line and column, and why (never read unlike
// Ultralytics; scripts/check-yaml-names.py compares both over seeded
// variants): anything libyaml or PyYAML refuses; a tab outside a quoted
// scalar (PyYAML refuses tabs as separation where libyaml takes them); a
// byte-order mark starting a later line (libyaml skips it, PyYAML does not);
// a tag other than !!str, !!seq and !!map; a merge key (<<) or =; a
// collection as a key; names that are empty (None), a list or a map, a date
// and time, or hold a NUL; a map key int() refuses or that is not ASCII;
// more than kMaxYoloClasses names; nesting deeper than 200; a file over
// kMaxYoloTextFileBytes. docs/formats.md lists them.
#pragma once

#include <string>
#include <vector>

namespace avdet {

// Throws InputError naming `path` (and the line and column) for what it
// refuses (above).
std::vector<std::string> ReadDataYamlNames(const std::string& path);

}  // namespace avdet
