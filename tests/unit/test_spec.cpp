// The spec-string parser: canonical forms and the clarity of its errors.
#include <gtest/gtest.h>

#include "accels/accelerator.h"
#include "accels/spec.h"

using namespace raybench;

namespace {

std::string error_of(const std::string& text) {
    try {
        parse_spec(text);
    } catch (const SpecError& e) {
        return e.what();
    }
    return "";
}

TEST(Spec, DefaultsAreFilledInCanonicalOrder) {
    EXPECT_EQ(parse_spec("brute").canonical(), "brute:kernel=mt");
    EXPECT_EQ(parse_spec("brute:kernel=wt").canonical(), "brute:kernel=wt");
    EXPECT_EQ(parse_spec("brute:kernel=mt64").kernel(), KernelKind::mt64);
}

TEST(Spec, UnknownAcceleratorListsTheKnownOnes) {
    const std::string e = error_of("nosuch:kernel=mt");
    EXPECT_NE(e.find("unknown accelerator 'nosuch'"), std::string::npos) << e;
    for (const AcceleratorInfo& info : accelerator_registry())
        EXPECT_NE(e.find(info.name), std::string::npos) << e;
}

TEST(Spec, UnknownValueListsTheAllowedOnes) {
    const std::string e = error_of("brute:kernel=foo");
    EXPECT_NE(e.find("accelerator 'brute': bad value 'foo' for 'kernel', expected one of mt, wt, mt64, wt64"), std::string::npos) << e;
}

TEST(Spec, UnknownKeyListsTheValidKeys) {
    const std::string e = error_of("brute:split=sah");
    EXPECT_NE(e.find("accelerator 'brute': unknown parameter 'split', expected one of kernel"), std::string::npos) << e;
}

TEST(Spec, MalformedParametersAreRejected) {
    EXPECT_NE(error_of("brute:kernel"), "");
    EXPECT_NE(error_of("brute:=mt"), "");
    EXPECT_NE(error_of("brute:kernel=mt,"), "");
    EXPECT_NE(error_of("brute:kernel=mt,kernel=wt"), "");
    EXPECT_NE(error_of(""), "");
}

TEST(Spec, ErrorsQuoteAShortPrintableExcerptOfALongOrBinaryToken) {
    const std::string long_token(100000, 'q');
    for (const std::string& text : {long_token, "bvh:" + long_token + "=1", "bvh:split=" + long_token,
                                    "bvh:" + long_token, "bvh:split=sah," + long_token + ","}) {
        const std::string e = error_of(text);
        EXPECT_NE(e.find("...' (100"), std::string::npos) << e.substr(0, 300);
        EXPECT_LT(e.size(), 600u) << e.substr(0, 300);
    }
    EXPECT_NE(error_of("bvh:split=\x01\n").find("'\\x01\\x0a'"), std::string::npos) << error_of("bvh:split=\x01\n");
}

TEST(Spec, EveryRegisteredDefaultParses) {
    for (const AcceleratorInfo& info : accelerator_registry()) {
        const Spec spec = parse_spec(info.name);
        // The canonical string is a fixed point of the parser.
        EXPECT_EQ(parse_spec(spec.canonical()).canonical(), spec.canonical());
    }
}

TEST(Spec, MakeAcceleratorRecordsTheCanonicalSpec) {
    const Mesh mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
    EXPECT_EQ(make_accelerator("brute:kernel=wt", mesh)->spec(), "brute:kernel=wt");
    EXPECT_THROW(make_accelerator("brute:kernel=x", mesh), SpecError);
}

}  // namespace
