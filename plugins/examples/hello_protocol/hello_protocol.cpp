// A template third-party packlab plugin: the protocol "hello", with one parameter (`greeting`),
// whose run() writes hello.txt into the output folder. Copy this folder to start your own.
#include <filesystem>
#include <fstream>
#include <memory>

#include <packlab/error.hpp>
#include <packlab/plugin.hpp>    // PACKLAB_PLUGIN: writes the C entry point packlab loads
#include <packlab/protocol.hpp>  // packlab::Protocol, packlab::ProtocolContext

namespace {

class HelloProtocol : public packlab::Protocol {
public:
    void run(packlab::ProtocolContext& ctx) override {
        // ctx.params holds the scene's [protocol] table, already validated against the schema
        // below with the defaults filled in. Refuse bad input (UserError) before writing anything.
        const std::string& greeting = ctx.params->string("greeting");
        std::filesystem::create_directories(ctx.out_dir);
        std::ofstream out(std::filesystem::path(ctx.out_dir) / "hello.txt");
        out << greeting << " from scene '" << ctx.scene->name << "' (seed " << ctx.scene->seed << ")\n";
        if (!out) throw packlab::UserError(ctx.out_dir + "/hello.txt: cannot write");
        if (ctx.log) *ctx.log << "hello: wrote " << ctx.out_dir << "/hello.txt\n";
    }
};

// Called once when packlab loads the plugin: declare each component's name, schema and factory.
void register_hello(packlab::Registry& registry) {
    packlab::Schema schema("hello", "an example protocol: writes a greeting into hello.txt");
    packlab::Param greeting;
    greeting.name = "greeting";
    greeting.type = packlab::ParamType::string;
    greeting.default_value = std::string("hello");
    greeting.doc = "the text written into hello.txt";
    schema.add(greeting);
    registry.add_protocol("hello", std::move(schema), [] { return std::make_unique<HelloProtocol>(); });
}

}  // namespace

// id (unique, reverse-domain style), the plugin's version, a one-line summary, the register function.
PACKLAB_PLUGIN("example.hello", "1.0.0", "example third-party plugin: the hello protocol", register_hello)
