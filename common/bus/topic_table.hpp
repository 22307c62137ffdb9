// Every topic of a rig in one table: its name (pam/<rig>/<what>), its type and the idl/ file that
// defines it, the QoS profile of its endpoints (deploy/profiles/pam_loopback.xml), who writes and who
// reads it (the identities of deploy/security/access.conf, which TopicTable.* checks against these
// rows), its partition, whether a dashboard may read it, and its protection (the topic rule of the
// governance pam-keys writes, checked too). Endpoints take their row (DdsContext::reader/writer: the
// profile and the name come from it); the topic tool's catalogue, the recordings' schemas and
// pam-foxglove's channels are made from it. Plain data, no DDS.
#pragma once

#include <string>
#include <vector>

namespace pam::bus {

struct TopicRow {
  std::string what;                           // plant/state
  std::string type;                           // pam::msg::PlantState
  std::string idl_file;                       // pam_plant.idl
  std::string profile;                        // per_sample: the data_writer / data_reader profile of its endpoints
  std::vector<std::string> writers, readers;  // identities (access.conf), besides the recorder, which reads all
  std::string partition;  // "" or "transfer" (the profile transfers: deploy/profiles/pam_loopback.xml)
  // The dashboard identity may read it. Not the topics the plant acts on (valve/command,
  // trial/command, operator/command): a reader holds its writer's payload key, and with it could make
  // a payload the plant takes (deploy/security/README.md); a dashboard finds u in controller/telemetry.
  bool dashboard = false;
  // In a recording by default (pamctl record without --all, with the recorder identity): the
  // dashboard's topics and the plant's commands.
  bool recorded = false;
  // Its governance topic rule (deploy/security/pam-keys): NONE, SIGN, ENCRYPT (metadata also
  // *_WITH_ORIGIN_AUTHENTICATION). Today every payload ENCRYPT, no metadata cipher, and none for the
  // whole RTPS message (Fast DDS 2.9.1 takes unprotected messages as plain: deploy/security/README.md).
  std::string metadata_protection = "NONE", data_protection = "NONE";

  std::string name(const std::string& rig) const { return "pam/" + rig + "/" + what; }
};

// Every row, in a fixed order (the per-sample topics first).
const std::vector<TopicRow>& topic_table();
// The row of `what` (plant/state); std::out_of_range naming it when there is none.
const TopicRow& topic_row(const std::string& what);

}  // namespace pam::bus
