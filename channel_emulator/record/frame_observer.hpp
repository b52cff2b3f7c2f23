// Something that watches a run's frames as they are recorded (the live view, tacc_replay
// --serve): told the record's header once, then every frame with its frames.csv row, in order.
// Called on the frame loop's thread: an observer must return quickly and never wait on I/O.
#pragma once

#include <string>

#include "idl/run_record.pb.h"

namespace tacc::channel {

class FrameObserver {
 public:
  virtual ~FrameObserver() = default;
  // The record's header, before the first frame.
  virtual void on_header(const idl::RecordHeader& header) = 0;
  // One frame as recorded, and its frames.csv row (RunAccumulator::add, trailing newline).
  virtual void on_frame(const idl::FrameRecord& frame, const std::string& csv_row) = 0;
  // No more frames: the run (or the replay) is over.
  virtual void on_end() = 0;
};

}  // namespace tacc::channel
