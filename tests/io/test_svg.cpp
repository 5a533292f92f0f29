// Tests of ase/io/svg.hpp: document structure, log axes, legends, bad input.
#include <ase/io/svg.hpp>

#include <cmath>
#include <fstream>

#include "support/catch.hpp"

namespace svg = ase::io::svg;

namespace {
size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST_CASE("svg: a V-g / V-f stack with legends, reference lines and a NaN gap", "[svg]") {
  svg::Plot vg, vf;
  vg.title = "V-g diagram";
  vg.x.label = "velocity U/(b omega_alpha)";
  vg.y.label = "damping g";
  vf.x.label = vg.x.label;
  vf.y.label = "frequency omega/omega_alpha";
  for (int m = 0; m < 2; ++m) {
    svg::Series g, f;
    g.name = f.name = "mode " + std::to_string(m + 1) + " <h&a>";
    for (int i = 0; i <= 40; ++i) {
      const double v = 0.1 * i;
      g.x.push_back(v);
      f.x.push_back(v);
      g.y.push_back(i == 20 ? std::nan("") : (m ? 0.05 * (v - 2) : -0.02 * v));
      f.y.push_back(m ? 1.0 - 0.1 * v : 0.4 + 0.05 * v);
    }
    vg.series.push_back(g);
    vf.series.push_back(f);
  }
  vg.ref_lines.push_back({true, 0.0, "g = 0"});
  const std::string s = svg::render_stack({vg, vf});
  CHECK(s.rfind("<?xml", 0) == 0);
  CHECK(s.find("</svg>") != std::string::npos);
  CHECK(count(s, "<path ") == 4);
  CHECK(s.find("mode 1 &lt;h&amp;a&gt;") != std::string::npos);  // escaped legend text
  CHECK(s.find("V-g diagram") != std::string::npos);
  CHECK(s.find("g = 0") != std::string::npos);
  CHECK(s.find("nan") == std::string::npos);
  CHECK(s.find("inf") == std::string::npos);
  // the NaN breaks the damping lines: two move-to commands each
  const size_t first = s.find("<path d=\"");
  const std::string d = s.substr(first, s.find('"', first + 9) - first);
  CHECK(count(d, "M") == 2);
}

TEST_CASE("svg: log axes use decades and skip non-positive values", "[svg]") {
  svg::Plot p;
  p.x.log = p.y.log = true;
  p.x.label = "frequency (rad/s)";
  p.y.label = "PSD";
  svg::Series s;
  s.name = "output";
  s.markers = true;
  for (int i = -2; i <= 30; ++i) {
    s.x.push_back(std::pow(10.0, 0.1 * i));
    s.y.push_back(i == 5 ? -1.0 : 1.0 / (1.0 + std::pow(10.0, 0.2 * i)));
  }
  const std::string out = svg::render(p.series.empty() ? (p.series.push_back(s), p) : p);
  CHECK(out.find(">0.1<") != std::string::npos);
  CHECK(out.find(">1000<") != std::string::npos);
  CHECK(out.find("nan") == std::string::npos);
  CHECK(count(out, "<circle") == s.x.size() - 1 + 1);  // all usable points plus the legend marker
}

TEST_CASE("svg: empty plot, equal aspect, and bad input", "[svg]") {
  svg::Plot p;
  p.equal_aspect = true;
  CHECK(svg::render(p).find("</svg>") != std::string::npos);
  svg::Series s;
  s.x = {1, 2};
  s.y = {1};
  p.series.push_back(s);
  REQUIRE_THROWS_WITH(svg::render(p), ASE_CONTAINS("2 x values and 1 y values"));
  p.series.clear();
  p.width = 10;
  REQUIRE_THROWS_WITH(svg::render(p), ASE_CONTAINS("at least 200 x 150"));
  REQUIRE_THROWS_WITH(svg::write("/nonexistent/dir/x.svg", {}), ASE_CONTAINS("cannot open"));
}

TEST_CASE("svg: characters XML forbids never reach the document", "[svg][reliability]") {
  svg::Plot p;
  p.title = std::string("title \x1b[2K with a NUL ") + '\0' + " and BEL \x07";
  p.x.label = "x \xff\xfe not UTF-8";
  svg::Series s;
  s.name = std::string("sensor\x07\x01") + '\0' + "<&>";
  s.x = {1, 2};
  s.y = {1, 2};
  p.series = {s};
  const std::string doc = svg::render(p);
  // well-formed XML 1.0: no C0 control but tab, newline and carriage return; valid UTF-8
  for (char c : doc) {
    const unsigned char u = static_cast<unsigned char>(c);
    CHECK((u >= 0x20 || u == '\n' || u == '\t' || u == '\r'));
  }
  CHECK(doc.find("\xff") == std::string::npos);
  CHECK(doc.find("sensor\xEF\xBF\xBD\xEF\xBF\xBD\xEF\xBF\xBD&lt;&amp;&gt;") != std::string::npos);
  CHECK(count(doc, "\xEF\xBF\xBD") >= 3 + 3 + 2);  // name 3, title ESC NUL BEL, label 2 bytes
  // valid UTF-8 text is kept as it is
  p.title = "ω_α, σ_w = 2 m/s";
  CHECK(svg::render(p).find("ω_α, σ_w = 2 m/s") != std::string::npos);
}
