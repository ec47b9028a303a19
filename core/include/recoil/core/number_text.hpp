// The one way recoil writes a number as text. Each place picks a style by
// name: the shortest text that reads back as the same double (CSV, JSON, the
// TOML recoil writes), a number of significant digits (messages, the tuning
// log), or a fixed number of decimals (report tables).
#pragma once

#include <charconv>
#include <string>
#include <system_error>

namespace recoil {

struct NumberFormat {
  enum class Style { shortest, significant, fixed };
  Style style = Style::shortest;
  int digits = 0;  // significant digits (significant) or digits after the point (fixed)

  // "0.1", "1e-05", "30": std::to_chars' shortest round trip.
  static constexpr NumberFormat shortest() { return {}; }
  // As printf's %.<digits>g: significant(6) is also what an std::ostream
  // writes by default ("1.04858e+06"), significant(17) reads back exactly.
  static constexpr NumberFormat significant(int digits) { return {Style::significant, digits}; }
  // As printf's %.<digits>f ("0.042" for fixed(3)).
  static constexpr NumberFormat fixed(int digits) { return {Style::fixed, digits}; }
};

// Appends `value` written in `format` to `out`; "inf", "-inf", "nan" and
// "-nan" as printf writes them.
inline void append_number_text(std::string& out, double value, NumberFormat format = NumberFormat::shortest()) {
  // A fixed double can take 309 digits before the point; grow until it fits.
  std::string buffer(64, '\0');
  for (;;) {
    char* const first = buffer.data();
    char* const last = first + buffer.size();
    const std::to_chars_result r =
        format.style == NumberFormat::Style::shortest
            ? std::to_chars(first, last, value)
            : std::to_chars(
                  first, last, value,
                  format.style == NumberFormat::Style::fixed ? std::chars_format::fixed : std::chars_format::general,
                  format.digits);
    if (r.ec == std::errc()) {
      out.append(first, r.ptr);
      return;
    }
    buffer.resize(buffer.size() * 2);
  }
}

inline std::string number_text(double value, NumberFormat format = NumberFormat::shortest()) {
  std::string out;
  append_number_text(out, value, format);
  return out;
}

// The shortest round trip, appended (CSV cells, JSON numbers).
inline void append_number(std::string& out, double value) { append_number_text(out, value); }

}  // namespace recoil
