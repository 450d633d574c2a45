"""The style sheet and the small script of the HTML report, as strings.

Everything is scoped under ``.slar`` so that the same rules work in a page of
their own and inside a notebook cell. The script only enhances: without it
(printing, a notebook that does not run scripts) every row is in the page.
It sorts a table by a click on a column head, filters rows by a text, and
pages long tables (a 1,000-model system has thousands of dataflows).
"""

from __future__ import annotations

import base64
import hashlib

CSS = """
.slar{font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;
 color:#1f2328;max-width:1280px;margin:0 auto;padding:0 16px 40px}
.slar h1{font-size:22px;margin:18px 0 4px}
.slar h2{font-size:18px;margin:28px 0 8px;padding-bottom:4px;border-bottom:1px solid #d0d7de}
.slar h3{font-size:15px;margin:18px 0 6px}
.slar code,.slar pre{font-family:ui-monospace,"DejaVu Sans Mono",Menlo,Consolas,monospace;
 font-size:12.5px}
.slar .sub{color:#59636e;margin:0 0 10px}
.slar nav a{margin-right:14px}
.slar a{color:#0969da;text-decoration:none}
.slar a:hover{text-decoration:underline}
.slar .ok{color:#1a7f37}.slar .bad{color:#cf222e}.slar .warn{color:#9a6700}
.slar .badge{display:inline-block;padding:1px 8px;border-radius:10px;font-weight:600;
 font-size:12px;color:#fff;background:#1a7f37}
.slar .badge.bad{background:#cf222e;color:#fff}.slar .badge.err{background:#6e7781;color:#fff}
.slar .cards{display:grid;grid-template-columns:repeat(auto-fill,minmax(230px,1fr));gap:12px}
.slar .card{border:1px solid #d0d7de;border-radius:8px;padding:10px 14px;
 border-top:4px solid #1a7f37;background:#fff}
.slar .card .loc{overflow-wrap:anywhere}
.slar .card.bad{border-top-color:#cf222e}.slar .card.err{border-top-color:#6e7781}
.slar .card h3{margin:0 0 4px;font-size:14px}
.slar .card ul{margin:4px 0 0;padding-left:18px;color:#444c56;font-size:13px}
.slar table{border-collapse:collapse;margin:6px 0 4px;font-size:13px}
.slar th,.slar td{border:1px solid #d0d7de;padding:3px 8px;text-align:left;vertical-align:top}
.slar th{background:#f6f8fa;font-weight:600}
.slar td.n{text-align:right;font-variant-numeric:tabular-nums}
.slar table.matrix td.cell{text-align:center;white-space:nowrap}
.slar td.fail a{color:inherit}
.slar td.pass{background:#dafbe1;color:#116329}.slar td.fail{background:#ffebe9;color:#a40e26;
 font-weight:600}.slar td.none{background:#f6f8fa;color:#8c959f}
.slar tr.row-bad td:first-child{border-left:3px solid #cf222e}
.slar article.v{border:1px solid #d0d7de;border-left:4px solid #cf222e;border-radius:6px;
 padding:4px 16px 12px;margin:14px 0;background:#fff}
.slar article.v.w{border-left-color:#bf8700}
.slar .msg{font-weight:600}
.slar .code{color:#cf222e;font-weight:700}.slar .w .code{color:#9a6700}
.slar pre.src{background:#f6f8fa;border:1px solid #d8dee4;border-radius:6px;padding:6px 10px;
 margin:4px 0 8px;overflow-x:auto;line-height:1.35}
.slar pre.src .ln{color:#8c959f;user-select:none}
.slar pre.src mark{background:#ffd8b5;color:inherit;border-radius:2px}
.slar pre.src .car{color:#cf222e}
.slar .loc{font-family:ui-monospace,"DejaVu Sans Mono",monospace;font-size:12px;color:#59636e}
.slar ul.notes{margin:4px 0;padding-left:20px}.slar ul.notes li{margin:2px 0}
.slar .help{background:#ddf4ff;border-radius:6px;padding:6px 10px;margin:8px 0}
.slar .tl-wrap{overflow-x:auto;border:1px solid #d8dee4;border-radius:6px;padding:6px;
 margin:8px 0 4px;background:#fff}
.slar table.legend{margin:4px 0;font-size:12.5px;border:none}
.slar table.legend th,.slar table.legend td{border:none;padding:1px 8px 1px 0;background:none}
.slar table.legend th{font-weight:600;padding-top:4px}
.slar .sw{display:inline-block;width:26px;height:0;border-top:3px solid currentColor;
 vertical-align:middle}
.slar .sw.dash{border-top-style:dashed}
.slar .sw.box{height:10px;width:16px;border:2px solid #C00000;background:#fff}
.slar svg.timeline{display:block;width:100%;height:auto}
.slar svg.timeline text{font:12px system-ui,"DejaVu Sans",sans-serif;fill:#102030}
.slar svg.timeline text.stitle{font-size:13px;font-weight:600}
.slar svg.timeline .job text{text-anchor:middle}
.slar svg.timeline .job rect{fill:#dce9f5;stroke:#4a6a8a;stroke-width:.8}
.slar svg.timeline .job.hot rect{fill:#fff;stroke:#C00000;stroke-width:2.4}
.slar svg.timeline .job:hover rect{fill:#ffe9a8}
.slar svg.timeline rect.s0{fill:#f2f2f2;stroke:#9a9a9a;stroke-width:.6}
.slar svg.timeline rect.s1{fill:#e6e6e6;stroke:#9a9a9a;stroke-width:.6}
.slar svg.timeline path.read{fill:none;stroke-width:2.2;opacity:.95}
.slar svg.timeline path.read:hover{stroke-width:3.4}
.slar svg.timeline text.lane{text-anchor:end;font-size:12.5px}
.slar svg.timeline text.ts{fill:#59636e;font-size:11px}
.slar svg.timeline text.tick{fill:#59636e;font-size:11.5px}
.slar svg.timeline line.axis{stroke:#59636e;stroke-width:.8}
.slar .chain td:first-child{font-family:ui-monospace,monospace;font-size:12px}
.slar .controls{margin:4px 0;font-size:12.5px;color:#59636e}
.slar .controls input{font:inherit;padding:2px 6px;width:240px;margin-right:10px}
.slar .controls button{font:inherit;margin:0 2px}
.slar th.sortable{cursor:pointer}.slar th.sortable:after{content:" \\2195";color:#8c959f}
.slar th[aria-sort=ascending]:after{content:" \\2191"}
.slar th[aria-sort=descending]:after{content:" \\2193"}
.slar .muted{color:#8c959f}.slar h3 .muted{font-weight:400;font-size:13px}
.slar footer{margin-top:30px;color:#8c959f;font-size:12px}
@media print{
 .slar{max-width:none;font-size:11px;padding:0}
 .slar nav,.slar .controls{display:none}
 .slar th.sortable:after{content:none}
 .slar tr[hidden]{display:table-row}
 .slar article.v,.slar .card,.slar .tl-wrap{break-inside:avoid}
 .slar .tl-wrap{overflow:visible;border:none}
 .slar svg.timeline{max-width:100%;height:auto}
 .slar a{color:inherit}
 .slar td.pass,.slar td.fail,.slar .badge{-webkit-print-color-adjust:exact;print-color-adjust:exact}
}
"""

JS = """
(function(){
"use strict";
var PAGE=50;
function num(s){var t=s.trim();if(t===""||t==="-")return null;var v=Number(t);
 return isNaN(v)?undefined:v;}
function setup(table){
 if(table.dataset.ready)return;table.dataset.ready="1";
 var body=table.tBodies[0];if(!body)return;
 var rows=Array.prototype.slice.call(body.rows);var shown=rows;var page=0;
 var bar=document.createElement("div");bar.className="controls";
 var few=rows.length<=10;
 var input=document.createElement("input");input.type="search";
 input.placeholder="filter rows";input.setAttribute("aria-label","filter rows");
 var info=document.createElement("span");
 var prev=document.createElement("button");prev.type="button";prev.textContent="\\u2190";
 var next=document.createElement("button");next.type="button";next.textContent="\\u2192";
 bar.appendChild(input);bar.appendChild(prev);bar.appendChild(info);bar.appendChild(next);
 if(!few)table.parentNode.insertBefore(bar,table);
 function draw(){
  var pages=Math.max(1,Math.ceil(shown.length/PAGE));if(page>=pages)page=pages-1;
  var lo=page*PAGE,hi=lo+PAGE;var keep=new Set(shown.slice(lo,hi));
  rows.forEach(function(r){r.hidden=!keep.has(r);});
  shown.slice(lo,hi).forEach(function(r){body.appendChild(r);});
  info.textContent=" "+(shown.length?lo+1:0)+"\\u2013"+Math.min(hi,shown.length)+
   " of "+shown.length+(shown.length<rows.length?" (filtered from "+rows.length+")":"")+" ";
  prev.disabled=page===0;next.disabled=page>=pages-1;
  var paged=rows.length>PAGE;prev.hidden=!paged;next.hidden=!paged;
 }
 input.addEventListener("input",function(){
  var q=input.value.toLowerCase();
  shown=rows.filter(function(r){return r.textContent.toLowerCase().indexOf(q)>=0;});
  page=0;draw();});
 prev.addEventListener("click",function(){page-=1;draw();});
 next.addEventListener("click",function(){page+=1;draw();});
 var heads=table.tHead?table.tHead.rows[0].cells:[];
 Array.prototype.forEach.call(heads,function(th,col){
  th.classList.add("sortable");th.tabIndex=0;
  function sort(){
   var asc=th.getAttribute("aria-sort")!=="ascending";
   Array.prototype.forEach.call(heads,function(h){h.removeAttribute("aria-sort");});
   th.setAttribute("aria-sort",asc?"ascending":"descending");
   var key=function(r){var c=r.cells[col];return c?c.textContent:"";};
   var numeric=rows.every(function(r){return num(key(r))!==undefined;});
   var cmp=function(a,b){var x=key(a),y=key(b);
    if(numeric){var p=num(x),q=num(y);p=p===null?-Infinity:p;q=q===null?-Infinity:q;
     return p-q;}
    return x.localeCompare(y);};
   rows.sort(function(a,b){return asc?cmp(a,b):cmp(b,a);});
   var order=new Map(rows.map(function(r,i){return [r,i];}));
   shown.sort(function(a,b){return order.get(a)-order.get(b);});
   rows.forEach(function(r){body.appendChild(r);});page=0;draw();}
  th.addEventListener("click",sort);
  th.addEventListener("keydown",function(e){if(e.key==="Enter")sort();});
 });
 draw();
}
document.querySelectorAll(".slar table.data").forEach(setup);
window.addEventListener("beforeprint",function(){
 document.querySelectorAll(".slar table.data tr[hidden]").forEach(function(r){r.hidden=false;});
});
})();
"""


def script_hash() -> str:
    """The CSP source that allows exactly the report's script (and nothing injected)."""
    digest = hashlib.sha256(JS.encode()).digest()
    return "'sha256-" + base64.b64encode(digest).decode() + "'"
