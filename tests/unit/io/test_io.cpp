#include <gtest/gtest.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pitsense/io/capture.hpp"
#include "pitsense/io/pcd.hpp"
#include "pitsense/io/serial.hpp"
#include "pitsense/io/socket.hpp"

using namespace pitsense;

TEST(Endpoint, ParsesHostAndPort) {
  auto e = io::parse_endpoint("127.0.0.1:25100");
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->host, "127.0.0.1");
  EXPECT_EQ(e->port, 25100);
}

TEST(Endpoint, RejectsMissingOrBadPortNamingTheText) {
  for (const char* bad : {"127.0.0.1", "host:", "h:70000", "h:12x"}) {
    auto e = io::parse_endpoint(bad);
    ASSERT_FALSE(e.ok()) << bad;
    EXPECT_NE(e.error().message.find(bad), std::string::npos);
  }
}

TEST(Udp, DeliversADatagramOnLoopbackAndReportsTheSender) {
  auto rx = io::UdpSocket::bind({"127.0.0.1", 0});
  ASSERT_TRUE(rx.ok()) << rx.error().to_string();
  auto tx = io::UdpSocket::sender();
  ASSERT_TRUE(tx.ok());
  const std::vector<uint8_t> msg = {1, 2, 3, 4, 5};
  ASSERT_TRUE(tx->send_to(msg, {"127.0.0.1", rx->local_port()}).ok());
  std::vector<uint8_t> buf(64);
  io::Endpoint from;
  auto n = rx->recv(buf, 1000, &from);
  ASSERT_TRUE(n.ok());
  ASSERT_EQ(n.value(), msg.size());
  EXPECT_EQ(std::vector<uint8_t>(buf.begin(), buf.begin() + 5), msg);
  EXPECT_EQ(from.host, "127.0.0.1");
}

TEST(Udp, ReportsAnOversizeDatagramAsTruncatedNotAsData) {
  auto rx = io::UdpSocket::bind({"127.0.0.1", 0});
  auto tx = io::UdpSocket::sender();
  ASSERT_TRUE(rx.ok() && tx.ok());
  std::vector<uint8_t> big(100, 7);
  ASSERT_TRUE(tx->send_to(big, {"127.0.0.1", rx->local_port()}).ok());
  std::vector<uint8_t> buf(10);
  auto n = rx->recv(buf, 1000);
  ASSERT_FALSE(n.ok());
  EXPECT_EQ(n.error().code, "truncated_datagram");
}

TEST(Udp, TimesOutWithZeroBytes) {
  auto rx = io::UdpSocket::bind({"127.0.0.1", 0});
  ASSERT_TRUE(rx.ok());
  std::vector<uint8_t> buf(10);
  auto n = rx->recv(buf, 20);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n.value(), 0u);
}

TEST(Tcp, ConnectsSendsAndSeesEof) {
  auto l = io::TcpListener::bind({"127.0.0.1", 0});
  ASSERT_TRUE(l.ok());
  auto c = io::TcpStream::connect({"127.0.0.1", l->local_port()}, 1000);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  auto s = l->accept(1000);
  ASSERT_TRUE(s.ok());
  const std::vector<uint8_t> msg = {9, 8, 7};
  ASSERT_TRUE(c->write_all(msg).ok());
  std::vector<uint8_t> buf(16);
  auto n = s->read(buf, 1000);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n.value(), 3u);
  { auto closing = std::move(c.value()); }
  auto eof = s->read(buf, 1000);
  ASSERT_FALSE(eof.ok());
  EXPECT_EQ(eof.error().code, "eof");
}

TEST(Tcp, ConnectToAClosedPortFails) {
  auto l = io::TcpListener::bind({"127.0.0.1", 0});
  ASSERT_TRUE(l.ok());
  const uint16_t port = l->local_port();
  { auto gone = std::move(l.value()); }
  auto c = io::TcpStream::connect({"127.0.0.1", port}, 500);
  EXPECT_FALSE(c.ok());
}

TEST(Pty, CarriesBytesFromMasterToSlave) {
  auto pty = io::open_pty();
  ASSERT_TRUE(pty.ok()) << pty.error().to_string();
  auto port = io::SerialPort::open(pty->slave_path, 115200);
  ASSERT_TRUE(port.ok()) << port.error().to_string();
  const std::string line = "$GPGGA,test*00\r\n";
  ASSERT_EQ(::write(pty->master.get(), line.data(), line.size()),
            static_cast<ssize_t>(line.size()));
  std::vector<uint8_t> buf(64);
  auto n = port->read(buf, 1000);
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(std::string(buf.begin(), buf.begin() + static_cast<long>(n.value())), line);
}

TEST(Serial, AppliesRawModeBaudFramingAndFlowControlAsConfigured) {
  auto pty = io::open_pty();
  ASSERT_TRUE(pty.ok()) << pty.error().to_string();
  io::SerialSettings s;  // 115200 8N1, no flow control
  auto port = io::SerialPort::open(pty->slave_path, s);
  ASSERT_TRUE(port.ok()) << port.error().to_string();
  termios t{};
  ASSERT_EQ(tcgetattr(port->fd(), &t), 0);
  EXPECT_EQ(cfgetospeed(&t), static_cast<speed_t>(B115200));
  EXPECT_EQ(cfgetispeed(&t), static_cast<speed_t>(B115200));
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(t.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);
  EXPECT_NE(t.c_cflag & CREAD, 0u);
  EXPECT_NE(t.c_cflag & CLOCAL, 0u);
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0u);  // raw: no line discipline
  EXPECT_EQ(t.c_iflag & (IXON | IXOFF | ICRNL | INLCR | IGNCR), 0u);
  EXPECT_EQ(t.c_oflag & OPOST, 0u);
  EXPECT_EQ(t.c_cc[VMIN], 0);
  EXPECT_EQ(t.c_cc[VTIME], 0);
  // The pty master shares the slave's attributes: the other end sees what was set.
  auto seen = io::read_serial_settings(pty->master.get());
  ASSERT_TRUE(seen.ok());
  EXPECT_EQ(seen.value(), s);

  io::SerialSettings other;
  other.baud = 9600;
  ASSERT_TRUE(io::parse_framing("8N2", other).ok());
  other.flow = io::SerialSettings::FlowControl::kRtsCts;
  auto port2 = io::SerialPort::open(pty->slave_path, other);
  ASSERT_TRUE(port2.ok()) << port2.error().to_string();
  ASSERT_EQ(tcgetattr(port2->fd(), &t), 0);
  EXPECT_EQ(cfgetospeed(&t), static_cast<speed_t>(B9600));
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_NE(t.c_cflag & CSTOPB, 0u);
  EXPECT_NE(t.c_cflag & CRTSCTS, 0u);
  EXPECT_EQ(port2->settings().value(), other);
  EXPECT_EQ(other.to_string(), "9600 8N2, RTS/CTS flow control");
}

TEST(Serial, RefusesSettingsTheDriverDidNotTakeNamingBoth) {
  auto pty = io::open_pty();
  ASSERT_TRUE(pty.ok());
  io::SerialSettings s;
  ASSERT_TRUE(io::parse_framing("7E1", s).ok());  // the Linux pty driver forces 8 bits, no parity
  auto port = io::SerialPort::open(pty->slave_path, s);
  ASSERT_FALSE(port.ok());
  EXPECT_EQ(port.error().code, "serial_settings_refused");
  EXPECT_NE(port.error().message.find("asked for 115200 7E1"), std::string::npos)
      << port.error().message;
  EXPECT_NE(port.error().message.find("the driver set 115200 8N1"), std::string::npos)
      << port.error().message;
}

TEST(Serial, ParsesFramingAndFlowControlAndNamesBadValues) {
  io::SerialSettings s;
  ASSERT_TRUE(io::parse_framing("8O1", s).ok());
  EXPECT_EQ(s.data_bits, 8);
  EXPECT_EQ(s.parity, io::SerialSettings::Parity::kOdd);
  EXPECT_EQ(s.stop_bits, 1);
  const auto bad = io::parse_framing("9N1", s);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("'9N1'"), std::string::npos);
  EXPECT_FALSE(io::parse_framing("8n1", s).ok());
  EXPECT_EQ(io::parse_flow_control("xonxoff").value(), io::SerialSettings::FlowControl::kXonXoff);
  EXPECT_FALSE(io::parse_flow_control("hardware").ok());
}

TEST(Serial, ReportsAHungUpPtyAsHangup) {
  auto pty = io::open_pty();
  ASSERT_TRUE(pty.ok());
  auto port = io::SerialPort::open(pty->slave_path, 115200);
  ASSERT_TRUE(port.ok());
  pty->master = io::Fd{};  // the far end goes away
  std::vector<uint8_t> buf(64);
  auto n = port->read(buf, 1000);
  ASSERT_FALSE(n.ok());
  EXPECT_EQ(n.error().code, "hangup");
}

TEST(Serial, RefusesAPathThatIsNotATerminal) {
  auto port = io::SerialPort::open("/dev/null", 115200);
  ASSERT_FALSE(port.ok());
  EXPECT_EQ(port.error().code, "not_a_tty");
}

TEST(Serial, RejectsAnUnsupportedBaudRate) {
  auto port = io::SerialPort::open("/dev/null", 12345);
  ASSERT_FALSE(port.ok());
  EXPECT_EQ(port.error().code, "bad_baud");
}

TEST(Pcd, WritesBinaryAndReadsBackEveryFieldByteForByte) {
  msg::PointCloud2 c;
  c.header.frame_id = "site";
  c.header.stamp = UtcTime{1'700'000'000'123'456'000};
  c.fields = {{"x", 0, msg::PointField::kFloat32, 1},   {"y", 4, msg::PointField::kFloat32, 1},
              {"z", 8, msg::PointField::kFloat32, 1},   {"lidar", 12, msg::PointField::kUint8, 1},
              {"echo", 13, msg::PointField::kUint8, 1}, {"beam", 14, msg::PointField::kUint16, 1}};
  c.point_step = 16;
  c.width = 3;
  c.row_step = 48;
  for (int i = 0; i < 48; ++i) c.data.push_back(static_cast<uint8_t>(i * 5 + 1));
  const std::string path = ::testing::TempDir() + "/io_test.pcd";
  ASSERT_TRUE(io::write_pcd(path, c).ok());
  auto back = io::read_pcd(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->width, 3u);
  EXPECT_EQ(back->point_step, 16u);
  EXPECT_EQ(back->data, c.data);
  ASSERT_EQ(back->fields.size(), c.fields.size());
  for (size_t i = 0; i < c.fields.size(); ++i) {
    EXPECT_EQ(back->fields[i].name, c.fields[i].name);
    EXPECT_EQ(back->fields[i].datatype, c.fields[i].datatype);
    EXPECT_EQ(back->fields[i].offset, c.fields[i].offset);
  }
  std::remove(path.c_str());
}

TEST(Pcd, RejectsACloudWhoseDataDoesNotMatchItsSize) {
  msg::PointCloud2 c;
  c.fields = {{"x", 0, msg::PointField::kFloat32, 1}};
  c.point_step = 4;
  c.width = 10;
  c.row_step = 40;
  c.data.resize(12);
  auto s = io::write_pcd(::testing::TempDir() + "/bad.pcd", c);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, "bad_cloud");
}

TEST(Pcd, ReadingAMissingFileIsAnErrorNamingIt) {
  auto r = io::read_pcd("/nonexistent/x.pcd");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "/nonexistent/x.pcd");
}

// Raw capture files (pitsense/io/capture.hpp): a restarted service continues its stream.
TEST(IoCapture, ARestartedServiceContinuesItsStreamAfterRepairingACutRecord) {
  namespace cap = pitsense::codec::capture;
  const std::string dir = ::testing::TempDir() + "/pitsense-capture-test";
  std::filesystem::remove_all(dir);
  const cap::StreamHeader h{cap::Kind::sync_udp, "sync", "127.0.0.1:5600"};
  const std::vector<uint8_t> a = {1, 2, 3}, b = {4, 5};
  {
    auto f = pitsense::io::CaptureFile::create(dir, h);
    ASSERT_TRUE(f.ok()) << f.error().to_string();
    ASSERT_TRUE(f->write(cap::Direction::from_device, a).ok());
    ASSERT_TRUE(f->write(cap::Direction::to_device, b).ok());
    EXPECT_EQ(f->records(), 2u);
  }
  const std::string path = dir + "/sync.pscap";
  // The process died inside a third record: 5 bytes of it on disk.
  const auto full = std::filesystem::file_size(path);
  {
    std::ofstream o(path, std::ios::binary | std::ios::app);
    o.write("PSRC\x01", 5);
  }
  {
    auto f = pitsense::io::CaptureFile::create(dir, h);
    ASSERT_TRUE(f.ok());
    EXPECT_EQ(std::filesystem::file_size(path), full);  // cut back to the complete records
    ASSERT_TRUE(f->write(cap::Direction::from_device, b).ok());
  }
  auto c = pitsense::io::read_capture(path);
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  EXPECT_FALSE(c->truncated_at.has_value());
  ASSERT_EQ(c->records.size(), 3u);
  EXPECT_EQ(c->records[0].bytes, a);
  EXPECT_EQ(c->records[1].direction, cap::Direction::to_device);
  EXPECT_EQ(c->records[2].bytes, b);
  EXPECT_LE(c->records[1].mono_ns, c->records[2].mono_ns);
  // Another stream under that name (another endpoint) replaces the file.
  {
    auto f = pitsense::io::CaptureFile::create(dir, {cap::Kind::sync_udp, "sync", "127.0.0.1:6000"});
    ASSERT_TRUE(f.ok());
  }
  auto d = pitsense::io::read_capture(path);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->header.endpoint, "127.0.0.1:6000");
  EXPECT_TRUE(d->records.empty());
  // A corrupt file is refused by the reader with its path and offset.
  {
    std::fstream o(path, std::ios::binary | std::ios::in | std::ios::out);
    o.seekp(0);
    o.write("X", 1);
  }
  auto e = pitsense::io::read_capture(path);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, "bad_magic");
  EXPECT_EQ(e.error().where, path + ": byte 0");
  std::filesystem::remove_all(dir);
}
