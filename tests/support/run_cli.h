#pragma once
// Running the cald program from a test as a user would: exit code, stdout and stderr.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

#include "support/test_data.h"

namespace cald::test {

struct Outcome {
    int code = -1;
    std::string out, err;
};

inline std::string slurp(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {(std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()};
}

/// Single-quotes a word for /bin/sh.
inline std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

inline std::string quote(const std::filesystem::path& p) { return quote(p.string()); }

/// Runs `cald ARGS` (ARGS already quoted as needed) with no input.
inline Outcome run_cald(const std::string& args) {
    const TempDir dir;
    const std::string command = quote(std::string(CALD_EXECUTABLE)) + " " + args + " >" +
                                quote((dir / "out").string()) + " 2>" +
                                quote((dir / "err").string()) + " </dev/null";
    const int status = std::system(command.c_str());
    Outcome run;
    run.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    run.out = slurp(dir / "out");
    run.err = slurp(dir / "err");
    if (run.code >= 128) {
        // A crash (a signal, or a sanitizer's abort) is never an expected outcome: its stderr
        // goes to the test's log whatever the test then checks, so the cause is on record.
        std::cerr << "cald " << args << "\n  died with code " << run.code << "; its stderr:\n"
                  << run.err << std::endl;
    }
    return run;
}

}  // namespace cald::test
