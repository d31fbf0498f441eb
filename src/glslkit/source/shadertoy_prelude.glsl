// Shadertoy's inputs, as https://www.shadertoy.com documents them; glslkit fills each one
// that the shader uses at every frame (time and frame advance with --frames).
uniform vec3 iResolution;           // viewport in pixels (z: pixel aspect, 1)
uniform float iTime;                // seconds since the first frame
uniform float iTimeDelta;           // seconds between frames
uniform float iFrameRate;           // frames per second
uniform int iFrame;                 // frame number, from 0
uniform float iChannelTime[4];      // seconds of each channel's playback
uniform vec3 iChannelResolution[4]; // each channel's size in pixels
uniform vec4 iMouse;                // xy: position while pressed, zw: where the press began
uniform vec4 iDate;                 // year, month (0-based), day, seconds since midnight
uniform float iSampleRate;          // sound sample rate (44100)
uniform sampler2D iChannel0;
uniform sampler2D iChannel1;
uniform sampler2D iChannel2;
uniform sampler2D iChannel3;
