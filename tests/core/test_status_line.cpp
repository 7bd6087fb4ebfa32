// hudor::StatusLine (issue 27): on a terminal one line redrawn in place, messages kept above it and
// the line ended by a newline at the end; elsewhere plain lines, the first, every N-th and the last.

#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "hudor/core/status_line.hpp"

TEST_CASE("a status line off a terminal appends the first, every N-th and the last update as whole lines") {
  std::ostringstream out;
  {
    hudor::StatusLine status(out, false, 3);
    for (int i = 1; i <= 7; ++i) status.update("episode " + std::to_string(i), i == 7);
    status.message("validation after episode 7\n");
  }
  CHECK(out.str() == "episode 1\nepisode 3\nepisode 6\nepisode 7\nvalidation after episode 7\n");
  CHECK(out.str().find('\r') == std::string::npos);
  CHECK(out.str().find('\x1b') == std::string::npos);
}

TEST_CASE("a status line on a terminal is redrawn in place, keeps messages above it and ends with a newline") {
  std::ostringstream out;
  {
    hudor::StatusLine status(out, true, 10);
    status.update("episode 1");
    status.update("episode 2");
    status.message("refused 3 commands\n");
    status.update("episode 3");
  }  // the destructor ends the line drawn in place
  CHECK(out.str() == "\repisode 1\x1b[K\repisode 2\x1b[K\r\x1b[Krefused 3 commands\n\repisode 2\x1b[K\repisode 3\x1b[K\n");

  std::ostringstream last;
  hudor::StatusLine status(last, true, 10);
  status.update("episode 9/9", true);  // the last update ends its line at once
  status.message("done\n");
  CHECK(last.str() == "\repisode 9/9\x1b[K\ndone\n");
}

TEST_CASE("a message before any status line is written as it is") {
  std::ostringstream out;
  hudor::StatusLine status(out, true, 10);
  status.message("hudor-train [paper_sliding/hudor]: 22 steps an episode\n");
  status.finish();
  CHECK(out.str() == "hudor-train [paper_sliding/hudor]: 22 steps an episode\n");
}
