# Writes OUT, a C++ file defining tacc::channel::live_view_page() as the text of IN (the live
# view's page), so the tools serve it without looking for a file. cmake -DIN=... -DOUT=... -P
file(READ ${IN} page)
string(FIND "${page}" ")tacc_page\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw string's delimiter")
endif()
file(WRITE ${OUT}.tmp "// Generated from channel_emulator/live/live_view.html by embed_page.cmake.\n"
  "#include \"channel_emulator/live/live_server.hpp\"\n\n"
  "namespace tacc::channel {\n\nconst std::string& live_view_page() {\n"
  "  static const std::string page = R\"tacc_page(${page})tacc_page\";\n  return page;\n}\n\n"
  "}  // namespace tacc::channel\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
