#include "polydem_post/vtk_error_capture.hpp"

#include <string_view>

namespace polydem {

void VtkErrorCapture::Execute(vtkObject* /*caller*/, unsigned long event_id, void* call_data) {
  if (event_id != vtkCommand::ErrorEvent || !message_.empty()) return;
  std::string_view text = call_data != nullptr ? static_cast<const char*>(call_data) : "unknown VTK error";
  if (const auto prefix_end = text.find("): "); prefix_end != std::string_view::npos) {
    text.remove_prefix(prefix_end + 3);
  }
  // The first line carries the message; any further lines are VTK's dump of the request.
  text = text.substr(0, text.find('\n'));
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.remove_suffix(1);
  message_ = text.empty() ? std::string("unknown VTK error") : std::string(text);
}

}  // namespace polydem
