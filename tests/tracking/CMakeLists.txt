# Trackers, masks and query points (hudor::vision, OpenCV). The real-video tests skip without
# ../shared/data/real.
if(NOT TARGET hudor::vision)
  return()
endif()
hudor_add_test(hudor_test_tracking
  SOURCES test_trackers.cpp test_masks.cpp test_real_videos.cpp
  LIBS hudor::vision)
