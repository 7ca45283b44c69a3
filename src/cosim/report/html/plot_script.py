"""The report's plot renderer: a small script that draws each plot as SVG in the page.

It reads the JSON of every ``div.cosim-plot`` (:mod:`cosim.report.html.plots`) and draws
its axes (rows x columns), traces in their ``order`` (line style, colour, width,
transparency), event and limit lines, and one legend per plot. Interaction: drag a box to
zoom (time panels of one plot share their time axis; y follows the data in view), double
click or "reset" to undo, hover for the value of every trace at that time (for an x-y
path, the nearest point), click a legend entry to hide or show that curve. Written here
rather than taken from a plotting library so the report stays small (tens of kB of script
instead of megabytes) and loads nothing. Text is set with ``textContent`` only.
"""

__all__ = ["PLOT_SCRIPT"]

PLOT_SCRIPT = r"""
(function(){
"use strict";
var NS="http://www.w3.org/2000/svg";
var PALETTE=["#1f77b4","#d62728","#2ca02c","#ff7f0e","#9467bd","#8c564b","#e377c2","#17becf","#7f7f7f","#bcbd22"];
var DASH={solid:"",dashed:"6 4",dotted:"1.5 3"};
var M={l:62,r:12,t:22,b:38};
var tip=document.createElement("div");tip.className="cosim-tip";document.body.appendChild(tip);
function el(tag,attrs,parent){var e=document.createElementNS(NS,tag);for(var k in attrs)e.setAttribute(k,attrs[k]);if(parent)parent.appendChild(e);return e;}
function txt(tag,attrs,s,parent){var e=el(tag,attrs,parent);e.textContent=s;return e;}
function ticks(a,b,n){var span=b-a;if(!(span>0))return[a];var step=Math.pow(10,Math.floor(Math.log10(span/n)));
 var err=span/n/step;if(err>=7.5)step*=10;else if(err>=3.5)step*=5;else if(err>=1.5)step*=2;
 var out=[],s=Math.ceil(a/step)*step;for(var v=s;v<=b+step*1e-9;v+=step)out.push(Math.abs(v)<step*1e-9?0:v);return out;}
function tickFmt(ts){var step=ts.length>1?Math.abs(ts[1]-ts[0]):Math.abs(ts[0])||1,top=Math.max.apply(null,ts.map(Math.abs));
 var d=Math.max(0,-Math.floor(Math.log10(step)+1e-9));
 if(top>=1e5||d>5)return function(v){return v===0?"0":v.toExponential(Math.max(0,Math.floor(Math.log10(top))-Math.floor(Math.log10(step))));};
 return function(v){return v.toFixed(d);};}
function fmtTip(v){return (Math.abs(v)>=1e5||(Math.abs(v)<1e-3&&v!==0))?v.toExponential(4):String(+v.toPrecision(6));}
function monotone(x){for(var i=1;i<x.length;i++)if(x[i]<x[i-1])return false;return true;}
function lower(x,v){var lo=0,hi=x.length;while(lo<hi){var m=(lo+hi)>>1;if(x[m]<v)lo=m+1;else hi=m;}return lo;}
function colorOf(plot,label,k){if(!(label in plot.colors))plot.colors[label]=PALETTE[Object.keys(plot.colors).length%PALETTE.length];return plot.colors[label];}
function dataRange(ax,hidden,xr){var x0=Infinity,x1=-Infinity,y0=Infinity,y1=-Infinity;
 ax.traces.forEach(function(t){if(hidden[t.label])return;for(var i=0;i<t.x.length;i++){var x=t.x[i],y=t.y[i];
  if(xr&&(x<xr[0]||x>xr[1]))continue;if(x<x0)x0=x;if(x>x1)x1=x;if(y<y0)y0=y;if(y>y1)y1=y;}});
 (ax.lines||[]).forEach(function(l){if(l.axis==="y"){if(l.value<y0)y0=l.value;if(l.value>y1)y1=l.value;}});
 if(!isFinite(x0)){x0=0;x1=1;}if(!isFinite(y0)){y0=0;y1=1;}
 if(y1===y0){var d=Math.abs(y0)*0.05||1;y0-=d;y1+=d;}else{var p=(y1-y0)*0.05;y0-=p;y1+=p;}
 if(x1===x0){x0-=0.5;x1+=0.5;}return [x0,x1,y0,y1];}
function Plot(div){
 var spec=JSON.parse(document.getElementById(div.getAttribute("data-plot")).textContent);
 this.div=div;this.spec=spec;this.hidden={};this.colors={};this.views=spec.axes.map(function(){return null;});this.sharedX=null;
 spec.axes.forEach(function(ax){ax.mono=ax.traces.map(function(t){return monotone(t.x);});
  ax.order=ax.traces.map(function(t,i){return i;}).sort(function(a,b){return (ax.traces[a].order-ax.traces[b].order)||(a-b);});},this);
 var self=this;spec.axes.forEach(function(ax){ax.traces.forEach(function(t,k){if(t.color)self.colors[t.label]=self.colors[t.label]||t.color;else colorOf(self,t.label,k);});});
 var bar=document.createElement("div");bar.className="bar";
 var b=document.createElement("button");b.type="button";b.textContent="reset zoom";b.onclick=function(){self.reset();};bar.appendChild(b);
 var hint=document.createElement("span");hint.textContent="drag to zoom, double-click to reset, hover for values, click a legend entry to hide it";bar.appendChild(hint);
 div.appendChild(bar);
 this.grid=document.createElement("div");this.grid.className="grid";spec.widths=spec.widths||spec.axes.slice(0,spec.cols).map(function(){return 1;});
 this.grid.style.gridTemplateColumns=spec.widths.map(function(w){return "minmax(0,"+w+"fr)";}).join(" ");div.appendChild(this.grid);
 this.legend=document.createElement("div");this.legend.className="legend";div.appendChild(this.legend);
 this.buildLegend();this.draw();}
Plot.prototype.reset=function(){this.views=this.views.map(function(){return null;});this.sharedX=null;this.draw();};
Plot.prototype.buildLegend=function(){var self=this;this.legend.textContent="";
 Object.keys(this.colors).forEach(function(label){var s=document.createElement("span");var i=document.createElement("i");
  i.style.borderTopColor=self.colors[label];s.appendChild(i);s.appendChild(document.createTextNode(label));
  if(self.hidden[label])s.className="off";s.onclick=function(){self.hidden[label]=!self.hidden[label];s.className=self.hidden[label]?"off":"";self.draw();};
  self.legend.appendChild(s);});};
Plot.prototype.draw=function(){var self=this,spec=this.spec;this.grid.textContent="";
 var total=this.grid.clientWidth||900,sum=spec.widths.reduce(function(a,b){return a+b;},0);
 this.sharedY={};spec.axes.forEach(function(ax,k){if(!ax.sharey||self.views[k])return;
  var xr=(spec.shared_x&&!ax.equal&&self.sharedX)?self.sharedX:(ax.xlim||null),d=dataRange(ax,self.hidden,xr),c=self.sharedY[ax.sharey];
  self.sharedY[ax.sharey]=c?[Math.min(c[0],d[2]),Math.max(c[1],d[3])]:[d[2],d[3]];});
 spec.axes.forEach(function(ax,k){self.drawAxes(ax,k,Math.max(200,Math.floor(total*spec.widths[k%spec.cols]/sum)-4));});};
Plot.prototype.drawAxes=function(ax,k,W){var self=this;
 if(ax.equal)W=Math.min(W,560);var H=ax.equal?W-40:(this.spec.cols>1?240:220);
 var svg=el("svg",{viewBox:"0 0 "+W+" "+H,width:W,height:H,"class":"axes","data-axes":String(k)});
 this.grid.appendChild(svg);
 var xr=this.views[k]?null:(this.spec.shared_x&&!ax.equal&&this.sharedX)?this.sharedX:(ax.xlim||null);
 var r=this.views[k]||dataRange(ax,this.hidden,xr);if(!this.views[k]&&xr){r[0]=xr[0];r[1]=xr[1];}
 if(!this.views[k]&&ax.sharey&&this.sharedY[ax.sharey]){r[2]=this.sharedY[ax.sharey][0];r[3]=this.sharedY[ax.sharey][1];}
 var pw=W-M.l-M.r,ph=H-M.t-M.b;
 if(ax.equal&&!this.views[k]){var sx=(r[1]-r[0])/pw,sy=(r[3]-r[2])/ph,s=Math.max(sx,sy),cx=(r[0]+r[1])/2,cy=(r[2]+r[3])/2;
  r=[cx-s*pw/2,cx+s*pw/2,cy-s*ph/2,cy+s*ph/2];}
 function X(v){return M.l+(v-r[0])/(r[1]-r[0])*pw;}function Y(v){return M.t+(r[3]-v)/(r[3]-r[2])*ph;}
 var cid=this.div.id+"-clip-"+k;var defs=el("defs",{},svg);var cp=el("clipPath",{id:cid},defs);el("rect",{x:M.l,y:M.t,width:pw,height:ph},cp);
 el("rect",{x:M.l,y:M.t,width:pw,height:ph,fill:"#fff",stroke:"#999"},svg);
 var xt=ticks(r[0],r[1],Math.max(3,Math.floor(pw/90))),yt=ticks(r[2],r[3],Math.max(3,Math.floor(ph/45))),fx=tickFmt(xt),fy=tickFmt(yt);
 xt.forEach(function(v){var x=X(v);el("line",{x1:x,x2:x,y1:M.t,y2:M.t+ph,stroke:"#eee"},svg);
  txt("text",{x:x,y:M.t+ph+14,"text-anchor":"middle","font-size":11,fill:"#444"},fx(v),svg);});
 yt.forEach(function(v){var y=Y(v);el("line",{x1:M.l,x2:M.l+pw,y1:y,y2:y,stroke:"#eee"},svg);
  txt("text",{x:M.l-4,y:y+4,"text-anchor":"end","font-size":11,fill:"#444"},fy(v),svg);});
 txt("text",{x:M.l+pw/2,y:H-6,"text-anchor":"middle","font-size":12},ax.xlabel||"",svg);
 txt("text",{x:12,y:M.t+ph/2,"text-anchor":"middle","font-size":12,transform:"rotate(-90 12 "+(M.t+ph/2)+")"},ax.ylabel||"",svg);
 txt("text",{x:M.l,y:14,"font-size":12,"font-weight":"600"},ax.title||"",svg);
 var g=el("g",{"clip-path":"url(#"+cid+")"},svg);
 ax.order.forEach(function(i){var t=ax.traces[i];if(self.hidden[t.label])return;var d=[];
  for(var j=0;j<t.x.length;j++){d.push((j?"L":"M")+X(t.x[j]).toFixed(1)+" "+Y(t.y[j]).toFixed(1));}
  el("path",{d:d.join(""),fill:"none",stroke:self.colors[t.label],"stroke-width":t.width,"stroke-opacity":t.alpha,
   "stroke-dasharray":DASH[t.style]||"","stroke-linejoin":"round","class":"trace"},g);});
 (ax.lines||[]).forEach(function(l){var a=l.axis==="x";var p=a?{x1:X(l.value),x2:X(l.value),y1:M.t,y2:M.t+ph}:{x1:M.l,x2:M.l+pw,y1:Y(l.value),y2:Y(l.value)};
  p.stroke="#555";p["stroke-dasharray"]="4 3";p["stroke-width"]=1;el("line",p,g);
  txt("text",a?{x:X(l.value)+3,y:M.t+11,"font-size":10,fill:"#555"}:{x:M.l+pw-3,y:Y(l.value)+(Y(l.value)<M.t+14?11:-3),"font-size":10,fill:"#555","text-anchor":"end"},l.label||"",g);});
 var cross=el("line",{y1:M.t,y2:M.t+ph,stroke:"#888",visibility:"hidden"},svg);
 var box=el("rect",{fill:"rgba(30,90,200,.12)",stroke:"#1e5ac8",visibility:"hidden"},svg);
 var start=null;
 function pos(ev){var b=svg.getBoundingClientRect();return [(ev.clientX-b.left)*W/b.width,(ev.clientY-b.top)*H/b.height];}
 function inv(p){return [r[0]+(p[0]-M.l)/pw*(r[1]-r[0]),r[3]-(p[1]-M.t)/ph*(r[3]-r[2])];}
 svg.addEventListener("mousedown",function(ev){start=pos(ev);ev.preventDefault();});
 svg.addEventListener("mousemove",function(ev){var p=pos(ev);
  if(start){var x0=Math.min(start[0],p[0]),y0=Math.min(start[1],p[1]);
   box.setAttribute("x",x0);box.setAttribute("y",y0);box.setAttribute("width",Math.abs(p[0]-start[0]));box.setAttribute("height",Math.abs(p[1]-start[1]));box.setAttribute("visibility","visible");}
  if(p[0]<M.l||p[0]>M.l+pw||p[1]<M.t||p[1]>M.t+ph){cross.setAttribute("visibility","hidden");tip.style.display="none";return;}
  var v=inv(p),lines=[];
  ax.traces.forEach(function(t,i){if(self.hidden[t.label]||!t.x.length)return;var j;
   if(ax.mono[i]){j=Math.min(t.x.length-1,lower(t.x,v[0]));if(j>0&&Math.abs(t.x[j-1]-v[0])<Math.abs(t.x[j]-v[0]))j--;}
   else{var best=Infinity;j=0;for(var q=0;q<t.x.length;q++){var dx=(X(t.x[q])-p[0]),dy=(Y(t.y[q])-p[1]),d2=dx*dx+dy*dy;if(d2<best){best=d2;j=q;}}}
   lines.push(t.label+": "+(ax.mono[i]?"":"x="+fmtTip(t.x[j])+" ")+fmtTip(t.y[j]));});
  cross.setAttribute("x1",p[0]);cross.setAttribute("x2",p[0]);cross.setAttribute("visibility","visible");
  tip.textContent=(ax.xlabel||self.spec.xname||"x")+" = "+fmtTip(v[0])+"\n"+lines.join("\n");tip.style.display="block";
  tip.style.left=(ev.clientX+14)+"px";tip.style.top=(ev.clientY+10)+"px";});
 svg.addEventListener("mouseleave",function(){cross.setAttribute("visibility","hidden");tip.style.display="none";});
 svg.addEventListener("mouseup",function(ev){if(!start)return;var p=pos(ev),s=start;start=null;box.setAttribute("visibility","hidden");
  if(Math.abs(p[0]-s[0])<5)return;var a=inv(s),b=inv(p);var xr=[Math.min(a[0],b[0]),Math.max(a[0],b[0])];
  if(self.spec.shared_x&&!ax.equal&&Math.abs(p[1]-s[1])<5){self.sharedX=xr;self.views=self.views.map(function(){return null;});}
  else if(Math.abs(p[1]-s[1])<5){self.views[k]=dataRange(ax,self.hidden,xr);self.views[k][0]=xr[0];self.views[k][1]=xr[1];}
  else{self.views[k]=[xr[0],xr[1],Math.min(a[1],b[1]),Math.max(a[1],b[1])];}
  self.draw();});
 svg.addEventListener("dblclick",function(){self.reset();});};
function init(){var divs=document.querySelectorAll("div.cosim-plot");for(var i=0;i<divs.length;i++){divs[i].cosimPlot=new Plot(divs[i]);}
 document.body.setAttribute("data-plots-drawn",String(divs.length));}
if(document.readyState==="loading")document.addEventListener("DOMContentLoaded",init);else init();
})();
"""
