// GET /problems and /problems/{slug}: each problem type of the api's catalogue as an HTML page,
// the target of every problem answer's "type" (a relative URI reference, problem.h).

#include <string>
#include <string_view>

#include "grasp/api/problem.h"
#include "grasp/render/render.h"
#include "server_impl.h"

namespace grasp::server {
namespace {

std::string page(std::string_view title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>" +
         render::escape_markup(title) + " - graspd</title></head>\n<body>\n" + body +
         "<p><a href=\"/problems\">Every problem type</a> · <a href=\"/openapi.json\">The "
         "OpenAPI document</a></p>\n</body>\n</html>\n";
}

std::string type_page(const api::ProblemType& t) {
  const std::string uri = std::string(api::kProblemTypeBase) + std::string(t.slug);
  return page(t.title, "<h1>" + render::escape_markup(t.title) + "</h1>\n<p>HTTP status <b>" +
                           std::to_string(t.status) + "</b>, problem type <code>" +
                           render::escape_markup(uri) + "</code> (RFC 9457 problem details, " +
                           "application/problem+json).</p>\n<p>" +
                           render::escape_markup(t.description) + "</p>\n");
}

std::string index_page() {
  std::string rows;
  for (const api::ProblemType& t : api::problem_types()) {
    const std::string slug = render::escape_markup(t.slug);
    rows += "<tr><td>" + std::to_string(t.status) + "</td><td><a href=\"/problems/" + slug + "\">" +
            slug + "</a></td><td>" + render::escape_markup(t.title) + "</td></tr>\n";
  }
  return page("Problem types",
              "<h1>Problem types</h1>\n<p>Every error graspd answers is an RFC 9457 problem "
              "whose <code>type</code> is one of these pages.</p>\n<table>\n<tr><th>status</th>"
              "<th>type</th><th>title</th></tr>\n" +
                  rows + "</table>\n");
}

}  // namespace

void Server::Impl::handle_problem(const httplib::Request& req, httplib::Response& res) {
  std::string body;
  if (req.path == "/problems" || req.path == "/problems/") {
    body = index_page();
  } else {
    const std::string_view slug = std::string_view(req.path).substr(api::kProblemTypeBase.size());
    const api::ProblemType* t = api::find_problem_type(slug);
    if (t == nullptr) {
      return problem(res, api::make_problem(404, "not-found",
                                            "graspd has no problem type \"" + std::string(slug) +
                                                "\"; GET /problems lists every one"));
    }
    body = type_page(*t);
  }
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Content-Security-Policy", "default-src 'none'; frame-ancestors 'none'");
  res.status = 200;
  res.set_content(body, "text/html; charset=utf-8");
}

}  // namespace grasp::server
