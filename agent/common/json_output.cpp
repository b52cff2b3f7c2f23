#include "agent/common/json_output.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace tacc {

namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;

void collect(const Descriptor* d, std::set<std::string>& int64_names,
             std::set<std::string>& string_names, std::set<const Descriptor*>& seen) {
  if (!seen.insert(d).second) return;
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_INT64:
      case FieldDescriptor::CPPTYPE_UINT64: int64_names.insert(f->name()); break;
      case FieldDescriptor::CPPTYPE_STRING: string_names.insert(f->name()); break;
      case FieldDescriptor::CPPTYPE_MESSAGE:
        collect(f->message_type(), int64_names, string_names, seen);
        break;
      default: break;
    }
  }
}

}  // namespace

std::string to_json_file_text(const google::protobuf::Message& message) {
  std::string json;
  google::protobuf::util::JsonPrintOptions opts;
  opts.add_whitespace = true;
  opts.preserve_proto_field_names = true;
  opts.always_print_primitive_fields = true;
  (void)google::protobuf::util::MessageToJsonString(message, &json, opts);
  std::set<std::string> int64_names, string_names;
  std::set<const Descriptor*> seen;
  collect(message.GetDescriptor(), int64_names, string_names, seen);
  for (const std::string& name : int64_names) {
    if (string_names.count(name)) continue;  // ambiguous: leave the mapping's strings alone
    // Scalars ("name": "12") and repeated fields (elements on their own lines) alike.
    const std::regex scalar("(\"" + name + "\": )\"(-?[0-9]+)\"");
    json = std::regex_replace(json, scalar, "$1$2");
  }
  return json + "\n";
}

bool read_json_file(const std::string& path, google::protobuf::Message* message) {
  std::ifstream in(path);
  if (!in) return false;
  std::stringstream buf;
  buf << in.rdbuf();
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = true;
  return google::protobuf::util::JsonStringToMessage(buf.str(), message, opts).ok();
}

}  // namespace tacc
