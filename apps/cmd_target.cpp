// `mother target --layout LAYOUT.yaml --out FILE.pdf|FILE.png` prints the bite-plane target at
// true scale (one outlined panel per face, a 50 mm scale bar); `mother target --grid ROWSxCOLS
// --tag-mm S --out FILE` prints a plain tag grid (ids 0..) for intrinsics-only sessions, and with
// --layout-out also writes that grid's layout YAML for `mother calibrate --layout`.
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "apps/command.hpp"
#include "apps/out_path.hpp"
#include "calib/layout.hpp"
#include "calib/target_print.hpp"

namespace mother::apps {
namespace {

using namespace mother::calib;

struct TargetCmd {
  std::string layout, grid, out, layout_out;
  double tag_mm = 30;
  double gap_mm = 0;  // 0: a quarter of the tag size
  PrintOptions print;
};

int run_target(const TargetCmd& o) {
  const char* cmd = "target";
  if (const ::mother::base::Status out_ok =
          ::mother::apps::check_out_paths({{"--out", o.out}, {"--layout-out", o.layout_out}});
      !out_ok.ok())
    return ::mother::apps::fail(out_ok.exit_code(), cmd, out_ok.message);
  if (o.layout.empty() == o.grid.empty()) return fail(2, cmd, "give either --layout or --grid");
  TargetLayout L;
  if (!o.layout.empty()) {
    base::Status s = TargetLayout::load(o.layout, &L);
    if (!s.ok()) return fail(2, cmd, s.message);
  } else {
    int rows = 0, cols = 0;
    if (std::sscanf(o.grid.c_str(), "%dx%d", &rows, &cols) != 2 || rows < 1 || cols < 1 ||
        rows * cols > 587)
      return fail(2, cmd, "--grid must be ROWSxCOLS with at most 587 tags, got '" + o.grid + "'");
    if (!(o.tag_mm >= 5 && o.tag_mm <= 500)) return fail(2, cmd, "--tag-mm must be in 5..500");
    L = TargetLayout::grid(rows, cols, o.tag_mm, o.gap_mm > 0 ? o.gap_mm : o.tag_mm / 4);
    L.source = "grid " + o.grid + " of " + std::to_string(int(o.tag_mm)) + " mm tags";
    if (!o.layout_out.empty()) {
      std::ofstream f(o.layout_out);
      f << std::setprecision(10) << "# mother target --grid " << o.grid << " --tag-mm " << o.tag_mm
        << "\nfamily: tag36h11\ntag_size_mm: " << o.tag_mm
        << "\ntarget_from_head: [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\ntags:\n";
      for (const TagGeometry& t : L.tags) {
        f << "  - id: " << t.id << "\n    corners:\n";
        for (const auto& c : t.corners_in_target)
          f << "      - [" << c.x() << ", " << c.y() << ", " << c.z() << "]\n";
      }
      if (!f) return fail(1, cmd, o.layout_out + ": cannot write");
    }
  }
  base::Status s = print_target(L, o.out, o.print);
  if (!s.ok()) return fail(s.exit_code(), cmd, s.message);
  std::cout << o.out << ": " << L.tags.size() << " tags of " << L.tag_size_mm
            << " mm, print at 100 % and check the 50 mm scale bar";
  if (o.out.size() > 4 && o.out.substr(o.out.size() - 4) == ".png")
    std::cout << " (" << o.print.dpi << " dpi)";
  std::cout << "\n";
  return 0;
}

void setup(CLI::App& root, Runner* run) {
  auto* cmd = root.add_subcommand("target", "Print the calibration target at true scale (PDF/PNG)");
  auto o = std::make_shared<TargetCmd>();
  cmd->add_option("--layout", o->layout, "Target layout YAML (e.g. fixtures/target.yaml)");
  cmd->add_option("--grid", o->grid, "A plain grid of tags instead, ROWSxCOLS");
  cmd->add_option("--tag-mm", o->tag_mm, "Grid tag size (black square), mm");
  cmd->add_option("--gap-mm", o->gap_mm, "Grid gap between tags, mm (default: tag/4)");
  cmd->add_option("--layout-out", o->layout_out, "With --grid: also write its layout YAML");
  cmd->add_option("--out", o->out, "Output FILE.pdf or FILE.png")->required();
  cmd->add_option("--dpi", o->print.dpi, "PNG resolution (dots per inch)");
  cmd->add_option("--page-mm", o->print.page_w_mm, "Page width, mm (height: --page-h-mm)");
  cmd->add_option("--page-h-mm", o->print.page_h_mm, "Page height, mm");
  *run = [o] { return run_target(*o); };
}
MOTHER_COMMAND(39, setup);

}  // namespace
}  // namespace mother::apps
