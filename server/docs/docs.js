// The API reference: Redoc draws the OpenAPI document this graspd serves (GET /openapi.json),
// so the page always shows the running server's contract. Without Redoc's script (a graspd built
// without the npm tooling), a link to the document instead.
'use strict';
const target = document.getElementById('reference');
if (typeof window.Redoc === 'undefined') {
  target.innerHTML = '<h1>graspd API reference</h1><p>This graspd was built without Redoc ' +
    '(the npm tooling scripts/install-deps installs). The OpenAPI 3.1 document: ' +
    '<a href="/openapi.json">/openapi.json</a>; the web viewer: <a href="/ui">/ui</a>.</p>';
} else {
  window.Redoc.init('/openapi.json', { expandResponses: '200', pathInMiddlePanel: true }, target);
}
