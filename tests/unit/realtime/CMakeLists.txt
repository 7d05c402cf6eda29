# tests/unit/realtime: the scheduling request and report (common/realtime/realtime.h) on a fake
# OS, then on this machine's kernel either way (FIFO granted or refused).
hvss_add_test(NAME realtime_test
  SOURCES realtime_test.cc
  LIBS hvss_realtime hvss_client nlohmann_json::nlohmann_json Threads::Threads
  LABELS unit)
