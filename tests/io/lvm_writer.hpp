// Test helper: LabVIEW measurement text (.lvm, Writer_Version 2) as Write To Measurement File
// writes it, from channels of samples: for the loader's tests and the fuzz seeds.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace sdofid::test {

struct LvmLayout {
  const char* x_columns = "One";  // No, One, Multi
  char sep = '\t';
  char decimal = '.';
  int segments = 1;
};

inline std::string lvm_cell(double v, char decimal) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  std::string s(buf);
  for (char& c : s) c = c == '.' ? decimal : c;
  return s;
}

// An .lvm text of the channels (equal lengths) at interval dx, as LabVIEW's Write To
// Measurement File writes it (Writer_Version 2).
inline std::string lvm_text(const std::vector<std::vector<double>>& ch, const std::vector<std::string>& names,
                     const std::vector<std::string>& units, double dx, const LvmLayout& l) {
  const std::string s(1, l.sep), x(l.x_columns);
  std::string t = "LabVIEW Measurement" + s + "\nWriter_Version" + s + "2\nReader_Version" + s +
                  "2\nSeparator" + s + (l.sep == ',' ? "Comma" : "Tab") + "\nDecimal_Separator" +
                  s + l.decimal + "\nMulti_Headings" + s + "No\nX_Columns" + s + x +
                  "\nTime_Pref" + s + "Relative\nOperator" + s + "lab\nDate" + s +
                  "2026/03/04\nTime" + s + "10:19:57.01\n***End_of_Header***" + s + "\n" + s + "\n";
  for (int seg = 0; seg < l.segments; ++seg) {
    t += "Channels" + s + std::to_string(ch.size()) + "\nSamples";
    for (const auto& c : ch) t += s + std::to_string(c.size());
    t += "\nY_Unit_Label";
    for (const auto& u : units) t += s + u;
    t += "\nX_Dimension";
    for (std::size_t c = 0; c < ch.size(); ++c) t += s + "Time";
    t += "\nX0";
    for (std::size_t c = 0; c < ch.size(); ++c) t += s + lvm_cell(0.0, l.decimal);
    t += "\nDelta_X";
    for (std::size_t c = 0; c < ch.size(); ++c) t += s + lvm_cell(dx, l.decimal);
    t += "\n***End_of_Header***" + s + "\n";
    std::string head = x == "No" ? "" : "X_Value";
    for (std::size_t c = 0; c < ch.size(); ++c) {
      if (x == "Multi" && c > 0) head += s + "X_Value";
      head += (head.empty() ? "" : s) + names[c];
    }
    t += head + s + "Comment\n";
    for (std::size_t i = 0; i < ch.front().size(); ++i) {
      std::string row;
      for (std::size_t c = 0; c < ch.size(); ++c) {
        if (x == "Multi" || (x == "One" && c == 0)) row += (row.empty() ? "" : s) + lvm_cell(static_cast<double>(i) * dx, l.decimal);
        row += (row.empty() ? "" : s) + lvm_cell(ch[c][i], l.decimal);
      }
      t += row + "\n";
    }
  }
  return t;
}

}  // namespace sdofid::test
