#include <cli.hpp>
#include <iostream>
#include <strata/core/errors.hpp>

namespace strata::examples {

int runProgram(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << e.what() << ", command line (see --help)\n";
    return 2;
  }
  try {
    return body();
  } catch (const BadInput& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    // A parameter the library refused (a sigma of zero, an empty range): bad input too.
    std::cerr << "error: " << e.what() << ", command line or configuration\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}

std::string sharedDataDir() { return STRATA_DATA_DIR; }

}  // namespace strata::examples
