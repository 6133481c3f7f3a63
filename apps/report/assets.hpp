#pragma once
// The report's page and its script, kept as files of their own (apps/report/assets/) and
// compiled in as string literals: apps/CMakeLists.txt writes them into report_assets.cpp from
// assets/report_assets.cpp.in when it configures.

namespace anpc::report::assets {

/// assets/page.html: the page, with the {{key}} marks render_html fills.
extern const char* const kPage;
/// assets/animation.js: the animations. Each run's poses and wheel distances come from the JSON
/// blob; the slider sets the time, and play advances it at five times real time.
extern const char* const kScript;

}  // namespace anpc::report::assets
