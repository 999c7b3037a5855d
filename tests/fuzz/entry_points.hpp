#pragma once
// Fuzzing entry points: each feeds bytes to one parser that a user can reach, the way haze
// feeds it a user's file or line. Used by the libFuzzer harnesses (harness.cpp, built with
// -DHAZE_FUZZ=ON by tools/fuzz) and by the regression test (test_fuzz_regressions.cpp), which
// replays every file in corpus/<name>/ and regressions/<name>/ through the same function.
//
// Each returns normally when the parser accepted the input or rejected it with its documented
// error (SceneError, ParseError, an {"error": ...} line). Anything else is a finding: another
// exception escapes, or the process crashes, hangs or trips a sanitizer.
#include <string_view>

namespace haze::fuzz {

// Scene file text (renderer/src/scene.cpp, parse_scene), with relative paths resolved in a
// folder that does not exist.
void scene(std::string_view bytes);
// IES LM-63 profile (fit/src/readers.cpp, parse_ies).
void ies(std::string_view bytes);
// EULUMDAT profile (parse_ldt).
void ldt(std::string_view bytes);
// CSV profile (parse_csv_profile).
void csv_profile(std::string_view bytes);
// A distribution file written by `haze fit`, through its one reader input::parse_distribution_file:
// of any kind (as haze fit reads it back), and as a scene reads it, of one kind (light, then phase)
// and turned into a PiecewiseCosine.
void distribution_file(std::string_view bytes);
// `haze airlight` input: the bytes split into lines at '\n', each parsed and evaluated by one
// AirlightQueries and its result serialised, as the command does.
void airlight_query(std::string_view bytes);

}  // namespace haze::fuzz
