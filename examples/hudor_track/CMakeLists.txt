# hudor-track: video + object mask -> point tracks (.npy) for hudor-reward. Needs OpenCV.
if(TARGET hudor::vision)
  hudor_add_app(hudor-track SOURCES main.cpp LIBS hudor::vision)
endif()
