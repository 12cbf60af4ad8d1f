// The static file handler against hostile request targets (STYLE.md 12): nothing outside the
// web root is ever served, whatever the encoding, and only allow-listed types are served.
#include <catch2/catch.hpp>

#include <filesystem>

#include "http_client.h"
#include "server/net/static_files.h"
#include "test_server.h"

using namespace rollout::testing;

namespace {

const std::string kSecret = "TOP-SECRET-OUTSIDE-THE-ROOT";

// dir/web is the root; dir/secret.txt, dir/web-evil/x.txt and dir/outside/ are outside it;
// web/link_out.txt and web/dir_out are symlinks leading outside.
void MakeTree(const TempDir& dir) {
  dir.Write("web/index.html", "<!doctype html><title>rollout</title>");
  dir.Write("web/app.js", "export const x = 1;");
  dir.Write("web/style.css", "body{}");
  dir.Write("web/sub/page.html", "<p>sub</p>");
  dir.Write("web/notes.md", "not on the allow-list");
  dir.Write("web/.hidden.txt", "dotfile");
  dir.Write("web/data.bin", "binary");
  dir.Write("secret.txt", kSecret);
  dir.Write("web-evil/x.txt", kSecret);
  dir.Write("outside/secret.txt", kSecret);
  std::filesystem::create_symlink(dir.path() / "secret.txt", dir.path() / "web/link_out.txt");
  std::filesystem::create_directory_symlink(dir.path() / "outside", dir.path() / "web/dir_out");
}

}  // namespace

TEST_CASE("static files: the viewer is served with its content types", "[http][static]") {
  TempDir dir;
  MakeTree(dir);
  TestServer server(TestConfig(dir));
  HttpClient client(server.port());
  auto r = client.Get("/");
  CHECK(r.status == 200);
  CHECK(r.header("content-type") == "text/html; charset=utf-8");
  CHECK(r.body.find("rollout") != std::string::npos);
  r = client.Get("/app.js");
  CHECK(r.status == 200);
  CHECK(r.header("content-type") == "text/javascript; charset=utf-8");
  CHECK(r.header("x-content-type-options") == "nosniff");
  r = client.Get("/style.css?v=3");
  CHECK(r.status == 200);
  CHECK(r.header("content-type") == "text/css; charset=utf-8");
  r = client.Get("/sub/page.html");
  CHECK(r.status == 200);
  CHECK(r.body == "<p>sub</p>");
  r = client.Get("/%61pp.js");  // an encoded plain letter is fine
  CHECK(r.status == 200);
  // Not on the allow-list / hidden / missing.
  CHECK(client.Get("/notes.md").status == 404);
  CHECK(client.Get("/data.bin").status == 404);
  CHECK(client.Get("/.hidden.txt").status == 404);
  CHECK(client.Get("/missing.html").status == 404);
}

TEST_CASE("static files: a table of traversal targets never leaves the root", "[http][static]") {
  TempDir dir;
  MakeTree(dir);
  TestServer server(TestConfig(dir));
  const std::vector<std::string> targets = {
      "/../secret.txt",
      "/sub/../../secret.txt",
      "/%2e%2e/secret.txt",
      "/%2E%2E/secret.txt",
      "/.%2e/secret.txt",
      "/%2e./secret.txt",
      "/sub/%2e%2e/%2e%2e/secret.txt",
      "/..%2fsecret.txt",
      "/..%2Fsecret.txt",
      "/%2e%2e%2fsecret.txt",
      "/sub%2f..%2f..%2fsecret.txt",
      "/..\\secret.txt",
      "/..%5csecret.txt",
      "/..%5Csecret.txt",
      "/sub%5c..%5c..%5csecret.txt",
      "/%252e%252e/secret.txt",
      "/%252e%252e%252fsecret.txt",
      "/%25%32%65%25%32%65/secret.txt",
      "/secret.txt%00.html",
      "/%00/../secret.txt",
      "/./../secret.txt",
      "/sub/./../../secret.txt",
      "//secret.txt",
      "/" + dir.path().string() + "/secret.txt",
      "/%2f" + dir.path().string().substr(1) + "/secret.txt",
      "/../web-evil/x.txt",
      "/link_out.txt",
      "/dir_out/secret.txt",
      "/dir_out/../secret.txt",
      "/%c0%ae%c0%ae/secret.txt",  // overlong UTF-8 dots
      "/..;/secret.txt",
      "/C:%5csecret.txt",
  };
  for (const auto& target : targets) {
    INFO(target);
    // A fresh connection per target: some are refused at the HTTP level and close it. Even a
    // request line the parser rejects gets its answer first (a 400 problem, HttpSession::OnRead),
    // so a connection closed without a response fails here.
    HttpClient client(server.port());
    const HttpResponse r = client.SendBytes(
        "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    CHECK((r.status == 400 || r.status == 404));
    CHECK(r.header("content-type") == "application/problem+json");
    CHECK(r.body.find(kSecret) == std::string::npos);
  }
}

TEST_CASE("static files: Resolve refuses every segment that is not a plain name",
          "[http][static]") {
  TempDir dir;
  MakeTree(dir);
  rollout::server::net::StaticFiles files(dir.path() / "web");
  auto ok = files.Resolve({"sub", "page.html"});
  REQUIRE(std::holds_alternative<rollout::server::net::ResolvedFile>(ok));
  CHECK(std::get<rollout::server::net::ResolvedFile>(ok).path ==
        std::filesystem::canonical(dir.path() / "web/sub/page.html"));
  for (const std::vector<std::string>& segments :
       std::vector<std::vector<std::string>>{{".."},
                                             {"sub", "..", "..", "secret.txt"},
                                             {"..", "secret.txt"},
                                             {".", "index.html"},
                                             {"../secret.txt"},
                                             {"..\\secret.txt"},
                                             {"sub", "", "page.html"},
                                             {std::string("index.html\0.txt", 15)},
                                             {"%2e%2e", "secret.txt"},
                                             {"link_out.txt"},
                                             {"dir_out", "secret.txt"}}) {
    INFO(segments.size());
    CHECK(std::holds_alternative<rollout::server::net::Problem>(files.Resolve(segments)));
  }
  // A root that does not exist serves nothing.
  rollout::server::net::StaticFiles none(dir.path() / "no-such-dir");
  CHECK(std::holds_alternative<rollout::server::net::Problem>(none.Resolve({"index.html"})));
}
