// `fluidize columns`: the dictionary of the output columns (io/columns.hpp), as Markdown (what
// docs/outputs.md holds) or as JSON.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "app/cli.hpp"
#include "io/columns.hpp"

namespace fluidize::app {

void register_columns(CLI::App& parent, Action& action) {
  auto* cmd = parent.add_subcommand(
      "columns",
      "Prints the dictionary of the CSV columns every verb writes: file, column, SI unit, definition\n"
      "(Markdown, as in docs/outputs.md; --json: a list of tables).");
  auto as_json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *as_json, "print JSON instead of Markdown");
  cmd->callback([&action, as_json] {
    action = [as_json] {
      if (const auto bad = io::check_column_names(); !bad.empty()) {
        for (const auto& b : bad) fmt::print(stderr, "fluidize columns: {}\n", b);
        return 1;
      }
      if (!*as_json) {
        fmt::print("{}", io::columns_markdown());
        return 0;
      }
      nlohmann::json out = nlohmann::json::array();
      for (const io::ColumnTable* t : io::columns::all()) {
        nlohmann::json cols = nlohmann::json::array();
        for (const auto& c : t->columns)
          cols.push_back({{"name", c.name}, {"unit", c.unit}, {"definition", c.definition}});
        out.push_back({{"file", t->file}, {"verb", t->verb}, {"columns", cols}});
      }
      fmt::print("{}\n", out.dump(1));
      return 0;
    };
  });
}

}  // namespace fluidize::app
