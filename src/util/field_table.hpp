#pragma once
// One row per field of a record: its name (the dataset / column name in files), its unit, and
// the member that holds it. Every loop over a record's fields (resize, permute, checkpoint,
// CSV) walks its table, so adding a field is one line in the table.
#include <string_view>

namespace dustdem {

template <class Record, class T>
struct Field {
  std::string_view name;
  std::string_view unit;
  T Record::*member;
};

}  // namespace dustdem
