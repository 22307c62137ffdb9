#pragma once
// pam-topic's commands on files (topic_app.cpp parses their options; topic_record.cpp,
// topic_info.cpp, topic_replay.cpp): record the rig's topics into
// MCAP, a recording's contents, a whole copy of one cut short, and its replay on a domain of its own. `stop` ends
// record and replay (SIGINT, SIGTERM). Exit codes as pam-topic's: 0, 1 (nothing came, a failure), 2 (usage), 130 (a
// replay stopped).
#include <atomic>
#include <string>
#include <vector>

namespace pam::services::topic {

int record_main(const std::string& rig, const std::string& out_file, bool all, double seconds,
                const std::vector<std::string>& until_files, const std::string& run_args, int domain, bool wait_for_run,
                const std::atomic<bool>& stop);
int info_main(const std::string& file, bool args_only);
// A whole, indexed copy of a recording (one cut short by kill -9: up to its last whole chunk) in
// `out_file`, which must not exist. Exit 1 when the recording held no message.
int recover_main(const std::string& file, const std::string& out_file);
int replay_main(const std::string& file, int domain, double rate, int live_domain, double wait_readers,
                const std::atomic<bool>& stop);

}  // namespace pam::services::topic
