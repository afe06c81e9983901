// The EDS / DCF reader (CiA 306): the test drive's EDS parses, values and $NODEID, the
// checks of an SDO write, and every malformed file is an error naming file:line.
#include <gtest/gtest.h>
#include <tasc/hal/canopen/eds.hpp>
#include <tasc/hal/config_error.hpp>

#include <fstream>
#include <string>

namespace {
using namespace tasc::hal;
using namespace tasc::hal::canopen;

const std::string eds_dir = std::string(TASC_SOURCE_DIR) + "/tests/hal/eds/";

std::string error_of(const std::string& text, int node = 3) {
  try {
    parse_device_description(text, "x.eds", node);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

// The smallest valid file, with `extra` appended and `objects` listed as optional objects.
std::string eds(const std::string& optional_list, const std::string& extra) {
  return "[DeviceInfo]\nVendorName=v\nProductName=p\n"
         "[MandatoryObjects]\nSupportedObjects=1\n1=0x1000\n"
         "[1000]\nParameterName=Device "
         "type\nObjectType=0x7\nDataType=0x0007\nAccessType=ro\nDefaultValue=0x192\n" +
         optional_list + extra;
}

TEST(Eds, TheTestDriveParses) {
  const auto d = load_device_description(eds_dir + "cia402_drive.eds", 5);
  EXPECT_FALSE(d->dcf);
  EXPECT_EQ(d->product_name, "CiA 402 test drive");
  const EdsObject* hb = d->find(0x1017, 0);
  ASSERT_NE(hb, nullptr);
  EXPECT_EQ(hb->data_type, data_type::unsigned16);
  EXPECT_EQ(hb->access, EdsAccess::rw);
  const EdsObject* cob = d->find(0x1800, 1);
  ASSERT_NE(cob, nullptr);
  EXPECT_EQ(cob->default_value, 0x80000185);  // $NODEID+0x80000180 with node 5
  const EdsObject* mode = d->find(0x6060, 0);
  ASSERT_NE(mode, nullptr);
  EXPECT_EQ(mode->low, -1);
  EXPECT_EQ(mode->high, 10);
  EXPECT_EQ(d->find(0x1018, 1)->name, "Vendor-ID");
  EXPECT_EQ(d->find(0x6060, 1), nullptr);
}

TEST(Eds, WritesAreCheckedAgainstAccessTypeAndRange) {
  const auto d = load_device_description(eds_dir + "cia402_drive.eds", 5);
  const std::string f = eds_dir + "cia402_drive.eds:";
  EXPECT_EQ(d->check_write(0x6083, 0, 5000, 4), "");
  EXPECT_EQ(d->check_write(0x6083, 0, 200000, 4),
            f + "527: object 0x6083:00 'Profile acceleration': 200000 is above HighLimit 100000");
  EXPECT_EQ(d->check_write(0x6083, 0, 0, 4),
            f + "526: object 0x6083:00 'Profile acceleration': 0 is below LowLimit 1");
  EXPECT_NE(d->check_write(0x6041, 0, 6, 2).find("'Statusword' is AccessType=ro (not writable)"),
            std::string::npos);
  EXPECT_NE(d->check_write(0x1017, 0, 20, 4).find("is UNSIGNED16 (2 bytes), the write has 4"),
            std::string::npos);
  EXPECT_NE(d->check_write(0x1017, 0, 70000, 2).find("70000 does not fit UNSIGNED16 (0..65535)"),
            std::string::npos);
  EXPECT_EQ(d->check_write(0x2000, 0, 1, 4),
            f.substr(0, f.size() - 1) + ": object 0x2000:00 is not in the description");
  EXPECT_EQ(d->check_write(0x6060, 0, 8, 1), "");
  EXPECT_NE(d->check_write(0x6060, 0, 11, 1).find("11 is above HighLimit 10"), std::string::npos);
  EXPECT_EQ(d->check_write(0x6071, 0, -3000, 2), "");  // a signed value
}

TEST(Eds, ValuesAndNodeIdExpressions) {
  std::int64_t v = 0;
  std::string why;
  ASSERT_TRUE(parse_eds_value("0x180", 0, v, why));
  EXPECT_EQ(v, 0x180);
  ASSERT_TRUE(parse_eds_value("010", 0, v, why));  // octal
  EXPECT_EQ(v, 8);
  ASSERT_TRUE(parse_eds_value("-42", 0, v, why));
  EXPECT_EQ(v, -42);
  ASSERT_TRUE(parse_eds_value("$NODEID+0x180", 7, v, why));
  EXPECT_EQ(v, 0x187);
  ASSERT_TRUE(parse_eds_value(" 0x600 + $nodeid ", 7, v, why));
  EXPECT_EQ(v, 0x607);
  EXPECT_FALSE(parse_eds_value("$NODEID+0x180", 0, v, why));
  EXPECT_EQ(why, "'$NODEID+0x180' uses $NODEID, but no node id is known");
  EXPECT_FALSE(parse_eds_value("$NODEID+$NODEID", 7, v, why));
  EXPECT_EQ(why, "'$NODEID+$NODEID' names $NODEID more than once");
  EXPECT_FALSE(parse_eds_value("0x18G", 7, v, why));
  EXPECT_FALSE(parse_eds_value("1+", 7, v, why));
  EXPECT_FALSE(parse_eds_value("", 7, v, why));
  EXPECT_FALSE(parse_eds_value("99999999999999999999999", 7, v, why));
  EXPECT_FALSE(parse_eds_value("0x7FFFFFFFFFFFFFFF+0x7FFFFFFFFFFFFFFF", 7, v, why));
}

TEST(Eds, BadLinesNameTheirLine) {
  EXPECT_EQ(error_of("[DeviceInfo]\nthis is not ini\n"),
            "x.eds:2: error: expected '[section]', 'key=value' or a ';' comment (got 'this is not ini')");
  EXPECT_EQ(error_of("VendorName=x\n[DeviceInfo]\n"),
            "x.eds:1: error: 'VendorName=x' before the first [section]");
  EXPECT_EQ(error_of("[DeviceInfo\n"),
            "x.eds:1: error: a section header must end with ']' (got '[DeviceInfo')");
  EXPECT_EQ(error_of("; c\n[DeviceInfo]\n[deviceinfo]\n"),
            "x.eds:3: error: section [deviceinfo] given twice (first at line 2)");
  EXPECT_EQ(error_of("[DeviceInfo]\nVendorName=a\nvendorname=b\n"),
            "x.eds:3: error: key 'vendorname' given twice in [DeviceInfo] (first at line 2)");
  EXPECT_EQ(error_of("[DeviceInfo]\n=1\n"), "x.eds:2: error: a key is missing before '='");
  EXPECT_EQ(error_of(std::string("[DeviceInfo]\nA=") + '\0' + "\n"),
            "x.eds:2: error: a NUL byte: not a text file");
  EXPECT_EQ(error_of("[DeviceInfo]\r\nVendorName=x\r\n[MandatoryObjects]\r\nSupportedObjects=1\r\n"),
            "x.eds:4: error: [MandatoryObjects]: SupportedObjects=1 but 0 entries");
}

TEST(Eds, MissingSectionsAndFields) {
  EXPECT_EQ(error_of("[MandatoryObjects]\nSupportedObjects=0\n"),
            "x.eds:1: error: missing section [DeviceInfo]");
  EXPECT_EQ(error_of("[DeviceInfo]\n"), "x.eds:1: error: missing section [MandatoryObjects]");
  EXPECT_EQ(error_of("[DeviceInfo]\n[MandatoryObjects]\nSupportedObjects=1\n1=0x1000\n"),
            "x.eds:4: error: object 0x1000 is listed but has no section [1000]");
  EXPECT_EQ(error_of(eds("", "[1001]\nParameterName=x\n")),
            "x.eds:13: error: section [1001] is an object that no object list names");
  const std::string opt = "[OptionalObjects]\nSupportedObjects=1\n1=0x1017\n";
  EXPECT_EQ(error_of(eds(opt, "[1017]\nParameterName=hb\nDataType=0x0006\n")),
            "x.eds:16: error: [1017]: missing AccessType (ro, wo, rw, rwr, rww or const)");
  EXPECT_EQ(error_of(eds(opt, "[1017]\nDataType=0x0006\nAccessType=rw\n")),
            "x.eds:16: error: [1017]: missing ParameterName");
  EXPECT_EQ(error_of(eds(opt, "[1017]\nParameterName=hb\nDataType=0x0006\nAccessType=readwrite\n")),
            "x.eds:19: error: [1017]: AccessType 'readwrite' is not one of ro, wo, rw, rwr, rww, const");
  EXPECT_EQ(error_of(eds(opt,
                         "[1017]\nParameterName=a\nObjectType=0x9\n[1017sub0]\nParameterName=n\n"
                         "DataType=0x0005\nAccessType=ro\n")),
            "x.eds:16: error: [1017]: an ARRAY or RECORD needs SubNumber (or CompactSubObj)");
  EXPECT_EQ(error_of(eds(opt,
                         "[1017]\nParameterName=a\nObjectType=0x9\nSubNumber=2\n[1017sub0]\nParameterName=n\n"
                         "DataType=0x0005\nAccessType=ro\n")),
            "x.eds:19: error: [1017]: SubNumber=2 but 1 sub-object sections [1017subN]");
  EXPECT_EQ(error_of(eds("[OptionalObjects]\nSupportedObjects=2\n1=0x1017\n2=0x1017\n",
                         "[1017]\nParameterName=hb\nDataType=0x0006\nAccessType=rw\n")),
            "x.eds:16: error: object 0x1017 listed twice (first at line 15)");
}

TEST(Eds, OutOfRangeValues) {
  const std::string opt = "[OptionalObjects]\nSupportedObjects=1\n1=0x1017\n";
  const std::string hb = "[1017]\nParameterName=hb\nDataType=0x0006\nAccessType=rw\n";
  EXPECT_EQ(
      error_of(eds(opt, hb + "DefaultValue=70000\n")),
      "x.eds:20: error: DefaultValue of object 0x1017:00 'hb': 70000 does not fit UNSIGNED16 (0..65535)");
  EXPECT_EQ(error_of(eds(opt, hb + "LowLimit=10\nHighLimit=5\n")),
            "x.eds:21: error: object 0x1017:00 'hb': HighLimit is below LowLimit (line 20)");
  EXPECT_EQ(error_of(eds(opt, hb + "LowLimit=10\nDefaultValue=5\n")),
            "x.eds:21: error: object 0x1017:00 'hb': DefaultValue is below LowLimit (line 20)");
  EXPECT_EQ(error_of(eds(opt, hb + "HighLimit=10\nParameterValue=50\n")),
            "x.eds:21: error: object 0x1017:00 'hb': ParameterValue is above HighLimit (line 20)");
  EXPECT_EQ(error_of(eds(opt, hb + "DefaultValue=-1\n")),
            "x.eds:20: error: DefaultValue of object 0x1017:00 'hb': -1 does not fit UNSIGNED16 (0..65535)");
  EXPECT_EQ(error_of(eds(opt, hb + "DefaultValue=$NODEID+65535\n")),
            "x.eds:20: error: DefaultValue of object 0x1017:00 'hb': $NODEID+65535 does not fit UNSIGNED16 "
            "(0..65535)");
  EXPECT_EQ(error_of(eds(opt, hb + "DefaultValue=$NODEID\n"), 0),
            "x.eds:20: error: DefaultValue of object 0x1017:00 'hb': '$NODEID' uses $NODEID, but no node id "
            "is known");
  // A signed object may give a negative value as its bits.
  EXPECT_EQ(
      error_of(eds(opt, "[1017]\nParameterName=t\nDataType=0x0003\nAccessType=rw\nDefaultValue=0xFFFF\n")),
      "no error");
}

TEST(Eds, MappingReferencesAreResolvedNotFollowed) {
  const std::string opt = "[OptionalObjects]\nSupportedObjects=2\n1=0x1A00\n2=0x6041\n";
  const std::string sw = "[6041]\nParameterName=Statusword\nDataType=0x0006\nAccessType=ro\nPDOMapping=1\n";
  const auto map = [&](const std::string& entry) {
    return eds(opt, sw +
                        "[1A00]\nParameterName=TPDO1 mapping\nObjectType=0x9\nSubNumber=2\n"
                        "[1A00sub0]\nParameterName=n\nDataType=0x0005\nAccessType=rw\nDefaultValue=1\n"
                        "[1A00sub1]\nParameterName=e1\nDataType=0x0007\nAccessType=rw\nDefaultValue=" +
                        entry + "\n");
  };
  EXPECT_EQ(error_of(map("0x60410010")), "no error");
  EXPECT_EQ(
      error_of(map("0x1A000120")),
      "x.eds:35: error: object 0x1A00:01 'e1': maps 0x1A00:01, a communication object (itself): a PDO maps "
      "application objects (0x2000..0xFFFF)");
  EXPECT_EQ(
      error_of(map("0x18000120")),
      "x.eds:35: error: object 0x1A00:01 'e1': maps 0x1800:01, a communication object (PDO parameters): a "
      "PDO maps application objects (0x2000..0xFFFF)");
  EXPECT_EQ(error_of(map("0x60640020")),
            "x.eds:35: error: object 0x1A00:01 'e1': maps 0x6064:00, which is not in the description");
  EXPECT_EQ(error_of(map("0x60410020")),
            "x.eds:35: error: object 0x1A00:01 'e1': maps 0x6041:00 with 32 bits, but it is UNSIGNED16");
  EXPECT_EQ(error_of(map("0x00060010")), "no error");  // a dummy UNSIGNED16
}

TEST(Eds, DcfNodeIdMustMatchTheConfiguration) {
  const std::string dcf = "[DeviceComissioning]\nNodeID=4\n" + eds("", "");
  EXPECT_EQ(error_of(dcf, 3),
            "x.eds:2: error: [DeviceComissioning] NodeID 4, but the configuration's node_id is 3");
  const auto d = parse_device_description(dcf, "x.dcf", 4);
  EXPECT_TRUE(d.dcf);
  EXPECT_EQ(d.node_id, 4);
  EXPECT_EQ(error_of("[DeviceComissioning]\nNodeID=200\n" + eds("", ""), 0),
            "x.eds:2: error: [DeviceComissioning] NodeID '200' is not a node id 1..127");
}

TEST(Eds, TheTestDcfHasItsParameterValues) {
  const auto d = load_device_description(eds_dir + "cia402_drive_node3.dcf", 3);
  EXPECT_TRUE(d->dcf);
  std::vector<std::uint32_t> keys;
  for (const EdsObject* o : d->configuration_writes())
    keys.push_back(DeviceDescription::key(o->index, o->subindex));
  EXPECT_EQ(keys, (std::vector<std::uint32_t>{DeviceDescription::key(0x6083, 0),
                                              DeviceDescription::key(0x6085, 0)}));
  EXPECT_EQ(d->find(0x6083, 0)->parameter_value, 5000);
}

TEST(Eds, HugeFilesAreRefusedAndLargeOnesParse) {
  const std::string path = ::testing::TempDir() + "/tasc_huge.eds";
  {
    std::ofstream out(path);
    out << "[DeviceInfo]\n";
    const std::string line = "; " + std::string(1000, 'x') + "\n";
    for (std::size_t n = 0; n <= kMaxEdsFileBytes / line.size(); ++n) out << line;
  }
  try {
    load_device_description(path, 1);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit of 4194304 bytes"), std::string::npos)
        << e.what();
  }
  // Many objects (a large manufacturer area) parse.
  std::string list = "[ManufacturerObjects]\nSupportedObjects=3000\n", objects;
  for (int k = 0; k < 3000; ++k) {
    char idx[8];
    std::snprintf(idx, sizeof idx, "%04X", 0x2000 + k);
    list += std::to_string(k + 1) + "=0x" + idx + "\n";
    objects +=
        std::string("[") + idx + "]\nParameterName=p\nDataType=0x0007\nAccessType=rw\nDefaultValue=1\n";
  }
  const auto d = parse_device_description(eds(list, objects), "big.eds", 1);
  EXPECT_EQ(d.objects().size(), 3001u);
  EXPECT_EQ(error_of("[DeviceInfo]\nA=" + std::string(5000, 'a') + "\n"),
            "x.eds:2: error: line longer than 4096 characters");
}

}  // namespace

namespace {

TEST(Eds, CompactSubObjectsAreExpanded) {
  const auto d = parse_device_description(
      eds("[OptionalObjects]\nSupportedObjects=1\n1=0x1016\n",
          "[1016]\nParameterName=Consumer heartbeat time\nObjectType=0x8\nCompactSubObj=3\nDataType=0x0007\n"
          "AccessType=rw\nDefaultValue=0\n"),
      "c.eds", 1);
  ASSERT_NE(d.find(0x1016, 0), nullptr);
  EXPECT_EQ(d.find(0x1016, 0)->default_value, 3);
  EXPECT_EQ(d.find(0x1016, 0)->access, EdsAccess::ro);
  ASSERT_NE(d.find(0x1016, 3), nullptr);
  EXPECT_EQ(d.find(0x1016, 3)->name, "Consumer heartbeat time 3");
  EXPECT_EQ(d.check_write(0x1016, 2, 0x7F0064, 4), "");
  EXPECT_EQ(d.find(0x1016, 4), nullptr);
}

}  // namespace
