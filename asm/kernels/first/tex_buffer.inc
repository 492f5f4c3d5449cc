; tex_buffer.inc -- the turbulence words a texture routine colours.
; Expects ECX = pixels (a multiple of 4). Sets EDI = turbulenceBuf, TEX_END[ESP] = its
; end, ZF = (no pixels). Clobbers EDX.

        mov   edi, OFFSET turbulenceBuf
        lea   edx, [edi+ecx*2]
        mov   TEX_END[esp], edx
        test  ecx, ecx
