// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Text for a terminal: a run folder's name, a scenario's string or a log's signal name may hold
//! control characters (an escape sequence that rewrites the screen or the title); these are shown
//! escaped (\x1b), the rest as it is. Line feeds and tabs stay.

#include <string>
#include <string_view>

namespace epclutch::io {

//! `s` with every C0 control character but '\n' and '\t', DEL and every C1 control (U+0080 to
//! U+009F, in UTF-8) written as \xNN (\u0080 ... for C1).
std::string terminal_safe(std::string_view s);

}  // namespace epclutch::io
