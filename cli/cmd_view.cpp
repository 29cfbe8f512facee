// romopt view DIR [DIR2 ...] [--port N] [--out FILE] [--seconds S]: serves a result folder's
// viewer page on localhost (several folders: their motions overlaid in one page).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "romopt/common/error.h"
#include "romopt/io/atomic_file.h"
#include "romopt/viewer/viewer.h"

namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The page of a result folder (or a page given directly).
fs::path page_of(const std::string& arg) {
  const fs::path p(arg);
  std::error_code ec;
  if (fs::is_regular_file(p, ec) && p.extension() == ".html") return p;
  if (!fs::exists(p, ec)) throw romopt::InputError(arg, "no such result folder");
  if (!fs::is_directory(p, ec)) throw romopt::InputError(arg, "expected a result folder or a viewer .html page");
  if (!fs::exists(p / "viewer.html")) {
    std::string hint;
    if (fs::is_directory(p / "gaits")) hint = " (this evaluate result has one page per task: " + (p / "gaits").string() + "/<i>_<j>.html)";
    throw romopt::InputError(arg, "no viewer.html in this folder" + hint +
                                      "; trajopt, simulate, track and evaluate results have one, model_optimization "
                                      "with settings.viewer");
  }
  return p / "viewer.html";
}

int parse_int(const std::string& s, const std::string& flag, long lo, long hi) {
  try {
    size_t used = 0;
    const long v = std::stol(s, &used);
    if (used == s.size() && v >= lo && v <= hi) return static_cast<int>(v);
  } catch (const std::exception&) {
  }
  throw romopt::InputError("--" + flag + " " + s, "expected a whole number from " + std::to_string(lo) + " to " + std::to_string(hi));
}

const char* content_type(const fs::path& p) {
  const std::string e = p.extension().string();
  if (e == ".html") return "text/html; charset=utf-8";
  if (e == ".js") return "text/javascript";
  if (e == ".json") return "application/json";
  if (e == ".csv") return "text/csv";
  if (e == ".png") return "image/png";
  return "application/octet-stream";
}

void send_all(int fd, const std::string& s) {
  const char* p = s.data();
  size_t left = s.size();
  while (left > 0) {
    const ssize_t n = ::send(fd, p, left, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
}

void respond(int fd, int code, const char* status, const std::string& type, const std::string& body) {
  std::ostringstream h;
  h << "HTTP/1.0 " << code << " " << status << "\r\nContent-Type: " << type << "\r\nContent-Length: " << body.size()
    << "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
  send_all(fd, h.str());
  send_all(fd, body);
}

/// One request: GET of the page (from memory) or of a file under root (no ".." components).
void serve_one(int fd, const fs::path& root, const std::string& page_name, const std::string& page) {
  std::string req;
  char buf[4096];
  while (req.find("\r\n\r\n") == std::string::npos && req.size() < 65536) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) return;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return;
    req.append(buf, static_cast<size_t>(n));
  }
  std::istringstream line(req.substr(0, req.find("\r\n")));
  std::string method, target;
  line >> method >> target;
  if (method != "GET") return respond(fd, 405, "Method Not Allowed", "text/plain", "GET only\n");
  target = target.substr(0, target.find_first_of("?#"));
  if (target == "/" || target == "/" + page_name) return respond(fd, 200, "OK", content_type(".html"), page);
  const fs::path rel = fs::path(target).relative_path().lexically_normal();
  for (const auto& part : rel)
    if (part == "..") return respond(fd, 403, "Forbidden", "text/plain", "outside the result folder\n");
  const fs::path file = root / rel;
  std::error_code ec;
  if (rel == "three.min.js" && !fs::is_regular_file(file, ec)) {
    // a page that shares one copy of three.js with others (e.g. "../three.min.js"): the toolkit's
    if (const auto three = romopt::viewer::three_js()) return respond(fd, 200, "OK", content_type(rel), *three);
  }
  if (rel.empty() || !fs::is_regular_file(file, ec)) return respond(fd, 404, "Not Found", "text/plain", "not found\n");
  respond(fd, 200, "OK", content_type(file), read_text(file));
}

int run_view(int argc, char** argv) {
  romopt::cli::Args args(argc, argv, {"port", "out", "seconds"}, {});
  args.require(0, "DIR (a result folder with viewer.html)");
  std::vector<fs::path> pages;
  for (const auto& a : args.positional()) pages.push_back(page_of(a));
  const bool port_given = args.value("port").has_value();
  int port = port_given ? parse_int(*args.value("port"), "port", 0, 65535) : 8765;
  const int seconds = args.value("seconds") ? parse_int(*args.value("seconds"), "seconds", 0, 86400 * 365) : 0;

  // the page: as written, or the pages' motions in one (the first solid, the others as ghosts)
  std::string page = read_text(pages.front());
  if (pages.size() > 1) {
    std::vector<nlohmann::json> data;
    std::vector<std::string> labels;
    for (size_t i = 0; i < pages.size(); ++i) {
      data.push_back(romopt::viewer::read_page_data(read_text(pages[i]), pages[i].string()));
      const fs::path dir = pages[i].parent_path();
      labels.push_back(fs::absolute(dir).lexically_normal().filename().string());
      if (labels.back().empty()) labels.back() = pages[i].stem().string();
    }
    std::string why;
    const auto three = romopt::viewer::three_js(&why);
    if (!three) throw romopt::InputError("three.js", why);
    page = romopt::viewer::page_html(romopt::viewer::merge_pages(data, labels), *three);
  } else {
    romopt::viewer::read_page_data(page, pages.front().string());  // a viewer page, or a clear error
  }
  if (const auto out = args.value("out")) {
    romopt::io::write_file_atomic(*out, page);
    std::cout << *out << "\n";
    return 0;
  }

  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw romopt::StudyError(std::string("view: no socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  auto bind_to = [&](int p) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(p));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  };
  if (!bind_to(port)) {
    if (port_given || errno != EADDRINUSE || !bind_to(0)) {
      const std::string err = std::strerror(errno);
      ::close(fd);
      throw romopt::InputError("--port " + std::to_string(port), "cannot listen on 127.0.0.1:" + std::to_string(port) +
                                                                    ": " + err + " (choose another, or 0 for any free port)");
    }
  }
  ::listen(fd, 16);
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  port = ntohs(bound.sin_port);
  const std::string name = pages.size() > 1 ? "viewer.html" : pages.front().filename().string();
  const fs::path root = pages.front().parent_path().empty() ? fs::path(".") : pages.front().parent_path();
  std::cout << "http://127.0.0.1:" << port << "/" << name << std::endl;
  std::cerr << "romopt view: serving " << (pages.size() > 1 ? "the overlay of " + std::to_string(pages.size()) + " results"
                                                             : root.string())
            << " on 127.0.0.1:" << port << (seconds > 0 ? " for " + std::to_string(seconds) + " s" : "; Ctrl-C stops")
            << "\n";
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  for (;;) {
    int wait_ms = -1;
    if (seconds > 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now()).count();
      if (left <= 0) break;
      wait_ms = static_cast<int>(left);
    }
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, wait_ms);
    if (r < 0 && errno != EINTR) break;
    if (r <= 0) continue;
    const int c = ::accept(fd, nullptr, nullptr);
    if (c < 0) continue;
    serve_one(c, root, name, page);
    ::close(c);
  }
  ::close(fd);
  return 0;
}

}  // namespace

ROMOPT_CLI_COMMAND("view", "serve a result's 3-D viewer page on localhost (several results: overlaid)",
                   "usage: romopt view DIR [DIR2 ...] [--port N] [--out FILE] [--seconds S]\n\n"
                   "Serves DIR/viewer.html (the page every trajopt, simulate, track and evaluate\n"
                   "result has; DIR may also be a page, e.g. an evaluate result's gaits/0_1.html)\n"
                   "and the folder's files on 127.0.0.1 and prints the address. The page also\n"
                   "works opened directly from the disk. With several results their motions are\n"
                   "drawn in one page, the first solid and the others as ghosts (the same robot).\n\n"
                   "  --port N     the port (default 8765, or any free one when it is taken; 0: any)\n"
                   "  --out FILE   write the page (the overlay) to FILE instead of serving it\n"
                   "  --seconds S  stop serving after S seconds (default: until interrupted)\n\n"
                   "Exit 0, or 2 on bad input (no such folder, no viewer page, a bad port).\n"
                   "docs/viewer.md describes the page.\n",
                   run_view)
