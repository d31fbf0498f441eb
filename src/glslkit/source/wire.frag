// glslkit's fragment stage for the wireframe overlay: the effect's own vertex, tessellation
// and geometry stages draw the lines, this gives them one colour (RenderDoc's overlay style),
// whatever the effect's own fragment shader would have made of them.
#ifdef GL_ES
precision mediump float;
#endif
#if __VERSION__ < 130 || __VERSION__ == 100
void main() { gl_FragColor = GLSLKIT_WIRE_COLOUR; }
#else
out vec4 _gk_wire;
void main() { _gk_wire = GLSLKIT_WIRE_COLOUR; }
#endif
