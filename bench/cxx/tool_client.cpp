// A C++ OpenRTM-aist (1.2 or 2.x) user of RH_HandCtrlWrapper's gripper service: a
// component whose service port "ComRHHandWrap" holds a consumer of com_tool_ctrl, as a
// C++ component calls gripper_open. The interop tests (tests/test_cxx_service_client.py)
// connect it to the component with rtcon or with RTSystemEditor's properties and drive it.
//
// It reads one operation name per line from stdin (gripper_open, gripper_close,
// gripper_stop, get_cond, get_mode), calls it through the consumer and prints one line:
//
//     RESULT <operation> <value>                   the operation's return value
//     RESULT <operation> NIL                       the consumer holds no object (not connected)
//     RESULT <operation> EXCEPTION <name>          a CORBA exception, by its name
//     RESULT <line> UNKNOWN                        not an operation of com_tool_ctrl
//
// At the end of stdin, or on SIGTERM or SIGINT, it shuts its manager down and exits.
//
//     bench-tool-client-cxx [--instance NAME] -f rtc.conf [OpenRTM options]
//
// NAME is the consumer's instance name (default com_tool_ctrl, the provider's: what rtcon
// matches). Built by bench/cxx/build.sh, with stubs omniidl generates from
// idl/ComToolCtrl.idl.
#include "ComToolCtrl.hh"

#include <rtm/CorbaConsumer.h>
#include <rtm/CorbaPort.h>
#include <rtm/DataFlowComponentBase.h>
#include <rtm/Manager.h>

#include "standalone_component.h"

#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

namespace
{
std::string g_instance = "com_tool_ctrl";

const standalone::Spec client_spec{"ToolCtrlClient",
                                   "a C++ consumer of RH_HandCtrlWrapper's com_tool_ctrl", "test"};

// The value of one operation, or the reason there is none.
std::string invoke(com_tool_ctrl_ptr tool, const std::string& operation)
{
  if (CORBA::is_nil(tool))
    {
      return "NIL";
    }
  try
    {
      CORBA::Long value = 0;
      if (operation == "gripper_open")
        value = tool->gripper_open();
      else if (operation == "gripper_close")
        value = tool->gripper_close();
      else if (operation == "gripper_stop")
        value = tool->gripper_stop();
      else if (operation == "get_cond")
        value = tool->get_cond();
      else if (operation == "get_mode")
        value = tool->get_mode();
      else
        return "UNKNOWN";
      return std::to_string(value);
    }
  catch (CORBA::Exception& error)  // system and user exceptions alike, by name
    {
      return std::string("EXCEPTION ") + error._name();
    }
}
}  // namespace

class ToolCtrlClient : public RTC::DataFlowComponentBase
{
public:
  explicit ToolCtrlClient(RTC::Manager* manager)
    : RTC::DataFlowComponentBase(manager), m_port("ComRHHandWrap")
  {
  }

  RTC::ReturnCode_t onInitialize() override
  {
    m_port.registerConsumer(g_instance.c_str(), "com_tool_ctrl", m_tool);
    addPort(m_port);
    return RTC::RTC_OK;
  }

  std::string call(const std::string& operation)
  {
    return invoke(m_tool._ptr(), operation);
  }

private:
  RTC::CorbaPort m_port;
  RTC::CorbaConsumer<com_tool_ctrl> m_tool;
};

int main(int argc, char** argv)
{
  std::vector<char*> rtm_argv{argv[0]};
  for (int i = 1; i < argc; ++i)
    {
      if (std::string(argv[i]) == "--instance" && i + 1 < argc)
        {
          g_instance = argv[++i];
        }
      else
        {
          rtm_argv.push_back(argv[i]);
        }
    }
  // The commands on a thread of their own, which raises SIGTERM at the end of stdin, so
  // that the end of stdin and a signal both end the process cleanly.
  return standalone::run<ToolCtrlClient>(
      rtm_argv, client_spec,
      [](ToolCtrlClient& client) {
        std::thread([&client] {
          std::string line;
          while (std::getline(std::cin, line))
            {
              std::printf("RESULT %s %s\n", line.c_str(), client.call(line).c_str());
              std::fflush(stdout);
            }
          kill(getpid(), SIGTERM);
        }).detach();
      },
      [](ToolCtrlClient& /*client*/) { return 0; });
}
