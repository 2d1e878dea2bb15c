// VTK reports a failed read through its output window (several lines on stderr) and a flag, not an
// exception. Observing the error events of the reader and its XML parser keeps that noise off the
// terminal and lets the caller turn the first message into one InputError naming the file.
#pragma once

#include <string>

#include <vtkCommand.h>

namespace polydem {

class VtkErrorCapture : public vtkCommand {
 public:
  static VtkErrorCapture* New() { return new VtkErrorCapture; }

  void Execute(vtkObject* caller, unsigned long event_id, void* call_data) override;

  bool failed() const { return !message_.empty(); }
  // The first line of the first error, without VTK's "vtkClassName (0x...): " prefix.
  const std::string& message() const { return message_; }

 private:
  VtkErrorCapture() = default;

  std::string message_;
};

}  // namespace polydem
